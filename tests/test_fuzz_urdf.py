"""Fuzzing the URDF loader: every mutated URDF loads or raises our own error, in a subprocess.

:func:`PlanarRobot.from_urdf` is given valid URDFs mutated in seeded random ways
(truncated, tags and attributes dropped, joint types swapped, NaN / inf / huge
numbers, zero-length axes, cycles, duplicate names, unknown meshes, binary
garbage, deeply nested junk, entity bombs...). Each case must either load -- and
then give finite kinematics that agree with Pinocchio -- or raise a
:class:`~planar_redundant.errors.PlanarRedundantError` with a non-empty message.

The cases run in a child process, so that a segfault or an abort inside
Pinocchio / urdfdom is reported as a failure naming the offending input instead
of killing the test run; a case that hangs is caught by a per-case timeout. The
child prints one JSON line per case; after a crash or a hang the parent starts a
new child at the next case, so one run reports every bad case.
"""

from __future__ import annotations

import json
import os
import random
import re
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import pytest

HERE = Path(__file__).resolve()
DATA_DIR = HERE.parent / "data"
PAPER_URDF = HERE.parent.parent / "urdf" / "planar_3r.urdf"
ROOT = HERE.parent.parent

#: Mutated cases per run (fixed seed: the same cases in every run).
N_MUTATED = 480
FUZZ_SEED = 20240607
#: Seconds a single case may take before it counts as a hang.
CASE_TIMEOUT = 20.0

URDF_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")
NASTY_NUMBERS = (
    "nan", "NaN", "-nan", "inf", "-inf", "Infinity", "1e308", "-1e308", "1e309", "1e999", "1e-320", "-0", "0",
    "1e6", "1e7", "-1e12", "123456789012345678901234567890", "0x10", "1,5", "", " ", "1 2", "abc", "1e", "--1", "\u0661",
)


@dataclass(frozen=True)
class Case:
    """One input to ``PlanarRobot.from_urdf``: the XML, the tip argument and how it was made."""

    id: str
    xml: str
    tip: str | None = None


# -- seeds ---------------------------------------------------------------------------------
def _seed_documents() -> list[tuple[str, str, str | None]]:
    """Valid URDFs to mutate: the shipped arm, the test URDFs and generated chains."""
    from planar_redundant.model.urdf import planar_chain_urdf

    docs = [("paper", PAPER_URDF.read_text(), None)]
    for name in ("prismatic", "gantry", "continuous", "fixed_middle", "flipped_axes", "planar_xz", "planar_yz", "tilted_base"):
        docs.append((name, (DATA_DIR / f"{name}.urdf").read_text(), None))
    docs.append(("branching", (DATA_DIR / "branching.urdf").read_text(), "tip_a"))
    docs.append(("chain_rpc", planar_chain_urdf([0.2, 0.3, 0.1], joint_types=["revolute", "prismatic", "continuous"], axis=(0, 1, 1)), None))
    docs.append(("chain_5r", planar_chain_urdf([0.1] * 5, base_xyz=(0.1, 0.2, 0.3), base_rpy=(0.4, 0.5, 0.6)), None))
    return docs


# -- mutators: (rng, xml) -> xml -----------------------------------------------------------
def _parse(xml: str) -> ET.Element | None:
    try:
        return ET.fromstring(xml)
    except ET.ParseError:
        return None


def _dump(root: ET.Element) -> str:
    return ET.tostring(root, encoding="unicode")


def _truncate(rng: random.Random, xml: str) -> str:
    return xml[: rng.randrange(0, len(xml) + 1)]


def _drop_element(rng: random.Random, xml: str) -> str:
    root = _parse(xml)
    if root is None:
        return xml
    pairs = [(parent, child) for parent in root.iter() for child in parent]
    if pairs:
        parent, child = rng.choice(pairs)
        parent.remove(child)
    return _dump(root)


def _drop_attribute(rng: random.Random, xml: str) -> str:
    root = _parse(xml)
    if root is None:
        return xml
    owners = [e for e in root.iter() if e.attrib]
    if owners:
        element = rng.choice(owners)
        del element.attrib[rng.choice(sorted(element.attrib))]
    return _dump(root)


def _swap_joint_type(rng: random.Random, xml: str) -> str:
    root = _parse(xml)
    if root is None:
        return xml
    joints = root.findall("joint")
    if joints:
        rng.choice(joints).set("type", rng.choice((*URDF_TYPES, "hinge", "", "REVOLUTE", "revolute ")))
    return _dump(root)


_NUMBER = re.compile(r"-?\d+(\.\d+)?(e-?\d+)?")


def _nasty_number(rng: random.Random, xml: str) -> str:
    matches = list(_NUMBER.finditer(xml))
    if not matches:
        return xml
    m = rng.choice(matches)
    return xml[: m.start()] + rng.choice(NASTY_NUMBERS) + xml[m.end() :]


def _set_attribute(rng: random.Random, xml: str, tag: str, attribute: str, values: tuple[str, ...]) -> str:
    root = _parse(xml)
    if root is None:
        return xml
    elements = list(root.iter(tag))
    if elements:
        rng.choice(elements).set(attribute, rng.choice(values))
    return _dump(root)


def _zero_axis(rng: random.Random, xml: str) -> str:
    root = _parse(xml)
    if root is None:
        return xml
    joints = [j for j in root.findall("joint") if j.get("type") != "fixed"]
    if joints:
        joint = rng.choice(joints)
        axis = joint.find("axis")
        if axis is None:
            axis = ET.SubElement(joint, "axis")
        axis.set("xyz", rng.choice(("0 0 0", "0.0 -0.0 0", "1e-12 0 0", "1e-320 0 0", "nan 0 1", "0 0 1e308")))
    return _dump(root)


def _cycle(rng: random.Random, xml: str) -> str:
    root = _parse(xml)
    if root is None:
        return xml
    links = [link.get("name") for link in root.findall("link") if link.get("name") is not None]
    if len(links) < 2:
        return xml
    joint = ET.SubElement(root, "joint", name=f"back_{rng.randrange(1000)}", type=rng.choice(("fixed", "revolute", "continuous")))
    a, b = rng.sample(links, 2)
    ET.SubElement(joint, "parent", link=a)
    ET.SubElement(joint, "child", link=b if rng.random() < 0.5 else links[0])
    ET.SubElement(joint, "axis", xyz="0 0 1")
    ET.SubElement(joint, "limit", lower="-1", upper="1", effort="1", velocity="1")
    return _dump(root)


def _self_or_swapped_parent(rng: random.Random, xml: str) -> str:
    root = _parse(xml)
    if root is None:
        return xml
    joints = root.findall("joint")
    if joints:
        joint = rng.choice(joints)
        parent, child = joint.find("parent"), joint.find("child")
        if parent is not None and child is not None:
            if rng.random() < 0.5:
                parent.set("link", child.get("link", ""))
            else:
                p, c = parent.get("link", ""), child.get("link", "")
                parent.set("link", c)
                child.set("link", p)
    return _dump(root)


def _duplicate_name(rng: random.Random, xml: str) -> str:
    root = _parse(xml)
    if root is None:
        return xml
    tag = rng.choice(("link", "joint", "material"))
    elements = root.findall(tag)
    if len(elements) >= 2:
        a, b = rng.sample(elements, 2)
        b.set("name", a.get("name", ""))
    elif elements:
        root.append(ET.fromstring(ET.tostring(elements[0])))
    return _dump(root)


def _unknown_mesh(rng: random.Random, xml: str) -> str:
    root = _parse(xml)
    if root is None:
        return xml
    links = root.findall("link")
    if links:
        link = rng.choice(links)
        kind = rng.choice(("visual", "collision"))
        holder = ET.SubElement(link, kind)
        geometry = ET.SubElement(holder, "geometry")
        filename = rng.choice(
            ("package://no_such_pkg/meshes/x.stl", "file:///no/such/file.dae", "meshes/missing.obj", "", "http://example.invalid/a.stl", "\u00e9\u00e8.stl")
        )
        attrs = {"filename": filename}
        if rng.random() < 0.5:
            attrs["scale"] = rng.choice(("1 1 1", "0 0 0", "nan 1 1", "1 1", "-1 -1 -1"))
        ET.SubElement(geometry, "mesh", attrs)
    return _dump(root)


def _nasty_geometry_or_inertia(rng: random.Random, xml: str) -> str:
    root = _parse(xml)
    if root is None:
        return xml
    links = root.findall("link")
    if links:
        link = rng.choice(links)
        value = rng.choice(NASTY_NUMBERS)
        if rng.random() < 0.5:
            inertial = ET.SubElement(link, "inertial")
            ET.SubElement(inertial, "origin", xyz=rng.choice(("0 0 0", f"{value} 0 0")), rpy="0 0 0")
            ET.SubElement(inertial, "mass", value=rng.choice(("1", "-1", "0", value)))
            ET.SubElement(inertial, "inertia", ixx=value, ixy="0", ixz="0", iyy="1", iyz="0", izz=rng.choice(("1", "-1", value)))
        else:
            visual = ET.SubElement(link, "visual")
            geometry = ET.SubElement(visual, "geometry")
            shape = rng.choice(("box", "cylinder", "sphere"))
            attrs = {"box": {"size": f"{value} 1 1"}, "cylinder": {"radius": value, "length": "1"}, "sphere": {"radius": value}}[shape]
            ET.SubElement(geometry, shape, attrs)
    return _dump(root)


def _nasty_limit_or_extras(rng: random.Random, xml: str) -> str:
    root = _parse(xml)
    if root is None:
        return xml
    joints = root.findall("joint")
    if joints:
        joint = rng.choice(joints)
        choice = rng.randrange(4)
        if choice == 0:
            limit = joint.find("limit")
            if limit is None:
                limit = ET.SubElement(joint, "limit")
            limit.set(rng.choice(("lower", "upper", "effort", "velocity")), rng.choice(NASTY_NUMBERS))
        elif choice == 1:
            ET.SubElement(joint, "dynamics", damping=rng.choice(NASTY_NUMBERS), friction=rng.choice(NASTY_NUMBERS))
        elif choice == 2:
            other = rng.choice(joints).get("name", "")
            ET.SubElement(joint, "mimic", joint=rng.choice((other, "no_such_joint", joint.get("name", ""))), multiplier=rng.choice(("1", "nan", "-2")))
        else:
            ET.SubElement(joint, "safety_controller", soft_lower_limit=rng.choice(NASTY_NUMBERS), k_velocity="1")
            ET.SubElement(joint, "calibration", rising=rng.choice(NASTY_NUMBERS))
    return _dump(root)


def _unknown_tags(rng: random.Random, xml: str) -> str:
    root = _parse(xml)
    if root is None:
        return xml
    parents = list(root.iter())
    parent = rng.choice(parents)
    junk = ET.SubElement(parent, rng.choice(("gazebo", "transmission", "foo", "link", "joint", "robot", "origin")))
    junk.set(rng.choice(("name", "xyz", "bar", "type", "link")), rng.choice(("x", "0 0 0", "", "nan", "base_link")))
    junk.text = rng.choice(("", "text", "<![CDATA[x]]>", "\u2603"))
    return _dump(root)


def _rename_reference(rng: random.Random, xml: str) -> str:
    root = _parse(xml)
    if root is None:
        return xml
    refs = [e for e in root.iter() if e.tag in ("parent", "child")]
    if refs:
        rng.choice(refs).set("link", rng.choice(("", "ghost", "base_link", " base_link", "link_1\n")))
    return _dump(root)


def _deep_nesting(rng: random.Random, xml: str) -> str:
    depth = rng.choice((100, 1000, 5000, 50_000))
    tag = rng.choice(("a", "link", "joint", "origin"))
    junk = f"<{tag}>" * depth + f"</{tag}>" * depth
    if "</robot>" in xml and rng.random() < 0.7:
        return xml.replace("</robot>", junk + "</robot>", 1)
    return f'<robot name="deep">{junk}</robot>'


def _entity_bomb(rng: random.Random, xml: str) -> str:
    levels = rng.choice((3, 5, 8))
    lines = ['<!ENTITY e0 "ha">'] + [f'<!ENTITY e{k} "{f"&e{k - 1};" * 10}">' for k in range(1, levels)]
    body = xml.split("?>", 1)[-1]
    body = re.sub(r"<!DOCTYPE[^>]*>", "", body)
    doc = f"<!DOCTYPE robot [{''.join(lines)}]>" + body
    if rng.random() < 0.5:
        return doc.replace('name="base_link"', f'name="&e{levels - 1};"', 1)
    return doc.replace("</robot>", f"<x>&e{levels - 1};</x></robot>", 1)


def _garbage(rng: random.Random, xml: str) -> str:
    size = rng.choice((0, 1, 16, 256, 4096))
    raw = bytes(rng.randrange(256) for _ in range(size))
    text = raw.decode("latin-1")
    choice = rng.randrange(5)
    if choice == 0:
        return text
    if choice == 1:
        return "<" + text
    if choice == 2:
        at = rng.randrange(len(xml) + 1)
        return xml[:at] + text + xml[at:]
    if choice == 3:
        return xml.replace("<robot", "<robot\x00", 1)
    return rng.choice(("", " ", "\n\t", "<", "<>", "<robot/>", "<robot>", "</robot>", "<?xml version='1.0'?>", "<robot name='x'></robot>"))


def _encoding_declaration(rng: random.Random, xml: str) -> str:
    body = xml.split("?>", 1)[-1] if xml.lstrip().startswith("<?xml") else xml
    encoding = rng.choice(("UTF-16", "latin-1", "bogus", "ascii", "UTF-8"))
    return f'<?xml version="1.0" encoding="{encoding}"?>' + body


MUTATORS = (
    _truncate, _drop_element, _drop_element, _drop_attribute, _swap_joint_type, _nasty_number, _nasty_number, _zero_axis,
    _cycle, _self_or_swapped_parent, _duplicate_name, _unknown_mesh, _nasty_geometry_or_inertia, _nasty_limit_or_extras,
    _unknown_tags, _rename_reference, _deep_nesting, _entity_bomb, _garbage, _encoding_declaration,
)


def make_cases(n: int = N_MUTATED, seed: int = FUZZ_SEED) -> list[Case]:
    """The seeded fuzz corpus: every seed document unchanged, then ``n`` mutants of 1-3 mutations."""
    rng = random.Random(seed)
    docs = _seed_documents()
    cases = [Case(f"valid:{name}", xml, tip) for name, xml, tip in docs]
    for k in range(n):
        name, xml, tip = rng.choice(docs)
        steps = [rng.choice(MUTATORS) for _ in range(rng.choice((1, 1, 1, 2, 3)))]
        for mutate in steps:
            try:
                xml = mutate(rng, xml)
            except RecursionError:  # ElementTree cannot re-serialise deeply nested junk: keep it as is
                pass
        if rng.random() < 0.05:
            tip = rng.choice(("tool0", "ghost", "", "base_link"))
        cases.append(Case(f"#{k}:{name}:" + "+".join(m.__name__.strip("_") for m in steps), xml, tip))
    return cases


# -- child process -------------------------------------------------------------------------
def _run_one(case: dict) -> dict:
    import numpy as np

    from planar_redundant.errors import PlanarRedundantError
    from planar_redundant.model.robot import PlanarRobot

    try:
        robot = PlanarRobot.from_urdf(case["xml"], tip=case["tip"])
    except PlanarRedundantError as exc:
        return {"outcome": "refused", "type": type(exc).__name__, "message": str(exc)}
    except BaseException as exc:  # every other kind is what this test looks for
        return {"outcome": "bug", "type": type(exc).__name__, "message": str(exc)[:500]}
    # It loaded: its kinematics must be usable (finite, and the batched FK equal to Pinocchio's).
    try:
        q = robot.neutral()
        fast, reference = robot.fk(q), robot.fk_pinocchio(q)
        if not (np.all(np.isfinite(fast)) and np.allclose(fast, reference, atol=1e-9)):
            return {"outcome": "bug", "type": "BadKinematics", "message": f"fk {fast} vs Pinocchio {reference}"}
        if not np.all(np.isfinite(robot.jacobian(q))):
            return {"outcome": "bug", "type": "BadKinematics", "message": "non-finite Jacobian at neutral"}
        robot.reach()
        repr(robot)
    except BaseException as exc:  # every other kind is what this test looks for
        return {"outcome": "bug", "type": type(exc).__name__, "message": "after loading: " + str(exc)[:500]}
    return {"outcome": "loaded", "type": "", "message": ""}


def _worker(cases_file: str, start: int) -> None:
    cases = json.loads(Path(cases_file).read_text(encoding="utf-8"))
    for index in range(start, len(cases)):
        print(json.dumps({"index": index, "event": "start"}), flush=True)
        result = _run_one(cases[index])
        print(json.dumps({"index": index, "event": "done", **result}), flush=True)


def _read_events(stdout_path: Path) -> list[dict]:
    events = []
    for line in stdout_path.read_text(encoding="utf-8", errors="replace").splitlines():
        try:
            events.append(json.loads(line))
        except json.JSONDecodeError:
            continue  # a library printing to stdout; ignore
    return events


def run_fuzz(cases: list[Case], workdir: Path) -> tuple[dict[int, dict], list[str]]:
    """Run every case in child processes; returns per-index results and descriptions of crashes / hangs."""
    cases_file = workdir / "cases.json"
    cases_file.write_text(json.dumps([{"id": c.id, "xml": c.xml, "tip": c.tip} for c in cases]), encoding="utf-8")
    results: dict[int, dict] = {}
    failures: list[str] = []
    start = 0
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH", "")]))}
    while start < len(cases):
        out_path = workdir / f"out_{start}.jsonl"
        with out_path.open("w", encoding="utf-8") as out:
            proc = subprocess.Popen(
                [sys.executable, str(HERE), "--fuzz-worker", str(cases_file), str(start)],
                stdout=out, stderr=subprocess.DEVNULL, env=env, cwd=str(workdir),
            )
            # Watch progress: a case that does not finish within CASE_TIMEOUT is a hang.
            last_index, last_change = -1, time.monotonic()
            while proc.poll() is None:
                time.sleep(0.05)
                events = _read_events(out_path)
                current = events[-1]["index"] if events else -1
                if current != last_index:
                    last_index, last_change = current, time.monotonic()
                elif time.monotonic() - last_change > CASE_TIMEOUT:
                    proc.kill()
                    proc.wait()
                    break
        events = _read_events(out_path)
        for event in events:
            if event["event"] == "done":
                results[event["index"]] = event
        started = [e["index"] for e in events if e["event"] == "start"]
        unfinished = [i for i in started if i not in results]
        if not unfinished:
            if proc.returncode not in (0, None):
                failures.append(f"worker exited with status {proc.returncode} after case {started[-1] if started else None}")
            break
        bad = unfinished[0]
        kind = f"hang (> {CASE_TIMEOUT:.0f} s)" if proc.returncode in (-9, None) else f"crash (exit status {proc.returncode})"
        failures.append(f"{kind} on case {cases[bad].id}, tip={cases[bad].tip!r}, input {cases[bad].xml[:300]!r}")
        start = bad + 1
    return results, failures


# -- the tests -----------------------------------------------------------------------------
def test_fuzz_corpus_is_seeded_and_varied():
    """Same seed, same cases; the corpus exercises every mutator and is a few hundred cases long."""
    a, b = make_cases(), make_cases()
    assert [c.xml for c in a] == [c.xml for c in b]
    assert len(a) >= 400
    used = {part for c in a for part in c.id.split(":")[-1].split("+")}
    assert {m.__name__.strip("_") for m in MUTATORS} <= used
    assert len({c.xml for c in a}) > 0.8 * len(a)


@pytest.mark.slow
def test_every_mutated_urdf_loads_or_raises_our_error(tmp_path):
    """No crash, no hang, no foreign exception: each case loads (with sane kinematics) or is refused
    with a PlanarRedundantError whose message is not empty."""
    cases = make_cases()
    results, failures = run_fuzz(cases, tmp_path)
    for index, result in sorted(results.items()):
        case = cases[index]
        if result["outcome"] == "bug":
            failures.append(f"{result['type']}: {result['message'][:200]} on case {case.id}, tip={case.tip!r}, input {case.xml[:300]!r}")
        elif result["outcome"] == "refused" and not result["message"].strip():
            failures.append(f"{result['type']} with an empty message on case {case.id}")
    missing = sorted(set(range(len(cases))) - set(results))
    crashed = len(failures)
    counts = {k: sum(r["outcome"] == k for r in results.values()) for k in ("loaded", "refused", "bug")}
    print(f"\nURDF fuzz: {len(cases)} cases, {counts['loaded']} loaded, {counts['refused']} refused, {counts['bug']} bugs, {crashed} failures")
    assert not failures, f"{len(failures)} of {len(cases)} cases failed:\n" + "\n".join(failures[:30])
    assert not missing
    # The corpus must exercise both outcomes, or the mutators have stopped doing their job.
    assert counts["loaded"] >= 30 and counts["refused"] >= 200


def test_a_crashing_case_is_reported_not_fatal(tmp_path, monkeypatch):
    """The harness itself: a worker that dies mid-case is reported with that case's input."""
    cases = [Case("fine", PAPER_URDF.read_text()), Case("boom", "<robot name='boom'/>"), Case("after", "<robot/>")]
    monkeypatch.setenv("PLANAR_REDUNDANT_FUZZ_CRASH_ON", "boom")
    results, failures = run_fuzz(cases, tmp_path)
    assert results[0]["outcome"] == "loaded" and results[2]["outcome"] == "refused"
    assert len(failures) == 1 and "crash" in failures[0] and "case boom" in failures[0] and "<robot name='boom'/>" in failures[0]


if __name__ == "__main__" and len(sys.argv) == 4 and sys.argv[1] == "--fuzz-worker":
    crash_on = os.environ.get("PLANAR_REDUNDANT_FUZZ_CRASH_ON")
    if crash_on:
        _original = _run_one

        def _run_one(case: dict) -> dict:  # type: ignore[no-redef]
            if case["id"] == crash_on:
                os.abort()
            return _original(case)

    _worker(sys.argv[2], int(sys.argv[3]))
