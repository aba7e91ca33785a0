"""planar_redundant._io: JSON encoding that round-trips, atomic writes that keep the file's mode."""

from __future__ import annotations

import errno
import json
import math
import os
import pickle
import stat
import subprocess
import sys

import numpy as np
import pytest

import planar_redundant as pr
from planar_redundant._io import atomic_write_bytes, atomic_write_text, decode, encode


def test_encode_then_decode_gives_back_values_and_strings_that_look_like_numbers() -> None:
    """Non-finite floats and the strings "nan" / "inf" / "-inf" / "\\x" survive JSON both ways, told apart."""
    value = {"a": [1.5, float("nan"), float("inf"), -float("inf")], "s": ["nan", "inf", "-inf", "\\x", "plain"], 3: True}
    back = decode(json.loads(json.dumps(encode(value), allow_nan=False)))
    assert math.isnan(back["a"][1]) and back["a"][0] == 1.5 and back["a"][2:] == [math.inf, -math.inf]
    assert back["s"] == ["nan", "inf", "-inf", "\\x", "plain"]
    assert back["3"] is True  # keys become strings, as in any JSON


def test_encode_turns_numpy_values_into_python_ones() -> None:
    """Arrays become lists and numpy scalars Python scalars of the same kind, floats bit for bit."""
    x = np.array([[0.1, 1 / 3]])
    out = encode({"x": x, "i": np.int64(7), "b": np.bool_(False), "f": np.float32(0.5)})
    assert out == {"x": [[0.1, 1 / 3]], "i": 7, "b": False, "f": 0.5}
    assert type(out["i"]) is int and type(out["b"]) is bool and type(out["f"]) is float
    assert json.loads(json.dumps(out))["x"] == x.tolist()


def test_atomic_write_replaces_the_content_and_keeps_the_mode(tmp_path) -> None:
    """A rewrite keeps the previous file's permissions; a new file in a new directory gets 0o666 & ~umask."""
    target = atomic_write_text(tmp_path / "sub" / "a.txt", "first")
    assert target.read_text() == "first"
    os.chmod(target, 0o640)
    atomic_write_bytes(target, b"second")
    assert target.read_bytes() == b"second"
    assert stat.S_IMODE(target.stat().st_mode) == 0o640
    assert sorted(p.name for p in target.parent.iterdir()) == ["a.txt"]  # no temporary left


# -- write errors: the project's own OutputError, naming the file asked for ------------------------
#: Run in a child process: the file size limit is the process's, and a full disk cannot be made at will.
#: SIGXFSZ ignored, so that a write past the limit fails with EFBIG instead of killing the process
#: (as `trap '' XFSZ; ulimit -f N` in a shell).
_FILE_TOO_LARGE = """
import errno, os, resource, signal, sys
signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
resource.setrlimit(resource.RLIMIT_FSIZE, (1000, 1000))
import planar_redundant as pr
from planar_redundant._io import atomic_write_chunks
target = sys.argv[1]
try:
    atomic_write_chunks(target, [b"x" * 600, b"y" * 600])
except pr.PlanarRedundantError as exc:
    assert isinstance(exc, OSError) and isinstance(exc, pr.OutputError), type(exc)
    print(exc.errno == errno.EFBIG, exc.filename == target, str(exc))
"""


def test_a_write_past_the_file_size_limit_raises_output_error_naming_the_target(tmp_path) -> None:
    """EFBIG while writing: pr.OutputError (also an OSError) naming the target and the reason; the previous
    content is kept and no temporary file is left."""
    target = tmp_path / "plan.json"
    target.write_text("previous")
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    env = dict(os.environ, PYTHONPATH=root)
    done = subprocess.run([sys.executable, "-c", _FILE_TOO_LARGE, str(target)], capture_output=True, text=True, env=env, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == f"True True cannot write {str(target)!r}: File too large"
    assert target.read_text() == "previous"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plan.json"]


def test_an_unwritable_place_raises_output_error_naming_the_target(tmp_path) -> None:
    """No such directory (/proc refuses new files, also to root) and a file where the directory should be:
    the message names the file asked for, never the hidden temporary one."""
    with pytest.raises(pr.OutputError) as info:
        atomic_write_text("/proc/x.csv", "t\n")
    assert str(info.value) == "cannot write '/proc/x.csv': No such file or directory"
    assert info.value.errno == errno.ENOENT and info.value.filename == "/proc/x.csv"
    assert isinstance(info.value, OSError) and isinstance(info.value, pr.PlanarRedundantError)
    (tmp_path / "file").write_text("in the way")
    with pytest.raises(OSError, match=r"cannot write '.*file/a\.txt': '.*file' is not a directory"):
        atomic_write_bytes(tmp_path / "file" / "a.txt", b"x")
    with pytest.raises(OSError, match=r"cannot write '.*file/sub/a\.txt': '.*file' is not a directory"):
        atomic_write_bytes(tmp_path / "file" / "sub" / "a.txt", b"x")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]


def test_output_error_pickles_with_its_fields() -> None:
    """A study's worker process hands errors back pickled: the message and the fields survive."""
    error = pickle.loads(pickle.dumps(pr.OutputError("/x/plan.json", "No space left on device", 28)))
    assert (str(error), error.errno, error.filename) == ("cannot write '/x/plan.json': No space left on device", 28, "/x/plan.json")


def test_plan_save_and_export_raise_output_error_naming_the_users_file(robot, tmp_path) -> None:
    """The public writers (plan JSON, trajectory CSV and ROS JSON, figures, HTML) go through the atomic writer."""
    plan = pr.plan(robot, pr.paper.line_path(n=4), method="analytic", seed=0)
    for write, name in (
        (lambda f: plan.save(f), "plan.json"),
        (lambda f: plan.export_trajectory(f), "x.csv"),
        (lambda f: plan.export_trajectory(f), "x.json"),
    ):
        with pytest.raises(pr.OutputError, match=rf"^cannot write '/proc/{name}': No such file or directory$"):
            write(f"/proc/{name}")
    (tmp_path / "file").write_text("in the way")
    with pytest.raises(pr.OutputError, match=r"cannot write '.*file/playback\.html'"):
        pr.viz.export_html(robot, plan, tmp_path / "file" / "playback.html")
