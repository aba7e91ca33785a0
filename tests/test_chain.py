"""planar_redundant.model.chain: tip choice, chain reduction, joint kinds and limits on Pinocchio models."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from planar_redundant.errors import URDFError
from planar_redundant.model.chain import (
    add_offset_frame,
    choose_tip,
    classify,
    joint_limits,
    joint_screws,
    reduce_to_chain,
)
from planar_redundant.model.urdf import planar_chain_urdf


def _model(**kwargs) -> pin.Model:
    return pin.buildModelFromXML(planar_chain_urdf(**kwargs))


def _refuse(name: str) -> None:
    raise AssertionError(f"build({name!r}) should not be called for a unique leaf")


def test_the_unique_moving_leaf_is_the_tip():
    assert choose_tip(_model(lengths=[0.4, 0.3]), None, None, "<test>", _refuse) == "tool0"


def test_a_given_tip_must_exist_and_be_moved_by_a_joint():
    model = _model(lengths=[0.4, 0.3])
    assert choose_tip(model, "link_1", None, "<test>", _refuse) == "link_1"
    with pytest.raises(URDFError, match=r"tip frame 'nope' is not in the model"):
        choose_tip(model, "nope", None, "<test>", _refuse)
    with pytest.raises(URDFError, match=r"tip frame 'base_link' is fixed to the base"):
        choose_tip(model, "base_link", None, "<test>", _refuse)


def test_several_leaves_are_refused_naming_the_usable_ones():
    """Leaves given by the caller: build() decides which candidates end a planar chain."""
    model = _model(lengths=[0.4, 0.3, 0.2])
    tried = []

    def build(name: str) -> None:
        tried.append(name)
        if name == "link_2":
            raise URDFError("not this one", "<test>")

    with pytest.raises(URDFError, match=r"2 leaf links \['tool0', 'link_2'\] \(planar chains end at \['tool0'\]\)"):
        choose_tip(model, None, ["tool0", "link_2"], "<test>", build)
    assert tried == ["tool0", "link_2"]


def test_reduce_to_chain_locks_only_joints_off_the_path_to_the_tip():
    model = _model(lengths=[0.4, 0.3, 0.2])
    assert reduce_to_chain(model, "tool0") is model  # nothing to lock
    reduced = reduce_to_chain(model, "link_2")
    assert list(reduced.names)[1:] == ["joint_1", "joint_2"]


def test_offset_frame_sits_at_the_offset_in_the_tip_frame():
    model = _model(lengths=[0.4, 0.3])
    moved, name = add_offset_frame(model, "tool0", np.array([0.1, 0.0, 0.0]))
    assert name == "tool0_offset" and not model.existFrame(name)  # the caller's model is untouched
    data = moved.createData()
    pin.framesForwardKinematics(moved, data, pin.neutral(moved))
    np.testing.assert_allclose(data.oMf[moved.getFrameId(name)].translation, [0.8, 0.0, 0.0], atol=1e-15)


def test_classify_and_limits_follow_the_urdf():
    model = _model(lengths=[0.4, 0.3, 0.2], joint_types=["revolute", "prismatic", "continuous"], limits=[(-1, 2), (0, 0.3), (0, 0)])
    joints = [classify(model, j, "<test>") for j in range(1, model.njoints)]
    assert [j.kind for j in joints] == ["revolute", "prismatic", "continuous"]
    lower, upper = joint_limits(model, joints, "<test>")
    np.testing.assert_array_equal(lower, [-1, 0, -np.inf])
    np.testing.assert_array_equal(upper, [2, 0.3, np.inf])


def test_joint_screws_give_axes_origins_and_tip_at_zero():
    model = _model(lengths=[0.4, 0.3], joint_types=["revolute", "prismatic"])
    data = model.createData()
    joints = [classify(model, j, "<test>") for j in range(1, model.njoints)]
    axes, centres, tip = joint_screws(model, data, joints, pin.neutral(model), model.getFrameId("tool0"))
    np.testing.assert_allclose(axes, [[0, 0, 1], [1, 0, 0]], atol=1e-15)
    np.testing.assert_allclose(centres, [[0, 0, 0], [0.4, 0, 0]], atol=1e-15)
    np.testing.assert_allclose(tip, [0.7, 0, 0], atol=1e-15)
