"""Design files that survive an edit (issue 18): ``branch`` in place of the start angles,
``pipe_distance`` in place of ``pipe_center``, and ``pipeclamp design fix`` for a file an edit made
stale. The solved values are checked against the loop equations written out here with numpy, and
the words ``open``/``crossed`` against the geometry they name."""

import math
import os
import re
import stat
import subprocess
import sys

import numpy as np
import pytest

import pipeclamp
from pipeclamp.cli import main
from pipeclamp.design import hand_from_json, parse_design
from pipeclamp.design.fix import fix_text
from pipeclamp.errors import DesignError

from conftest import REFERENCE_TEXT

#: The start-angle lines of each reference hand, as the shipped file writes them.
START_LINES = {
    "master": "p1_start = 85.649            # deg, at s = stroke[0]\np2_start = -17.354           # deg\n",
    "positioning": "p1_start = 74.860\np2_start = -14.981\n",
    "adjusting": "p1_start = 141.451\np2_start = 175.428\n",
}
CENTER_LINES = {
    "master": "pipe_center = [0.305, 0.060]   # m, on the symmetry line y = l3\n",
    "positioning": "pipe_center = [0.307, 0.050]   # m, on the symmetry line y = l3\n",
    "adjusting": "pipe_center = [0.200, 0.0]     # m, on the symmetry line y = 0 (the cylinder's axis)\n",
}
DISTANCES = {"master": 0.305, "positioning": 0.307, "adjusting": 0.200}


def edited(text=REFERENCE_TEXT, **hands):
    """``text`` with, per hand, ``start`` (the start-angle lines) and ``center`` (the pipe_center line)
    replaced, and other ``old -> new`` replacements inside that hand's table."""
    for name, changes in hands.items():
        head, rest = text.split(f"[hands.{name}]\n", 1)
        m = re.search(rf"^\[hands\.(?!{name}\.)", rest, re.M)  # the next hand's table
        body, sep, tail = (rest[:m.start()], "", rest[m.start():]) if m else (rest, "", "")
        for old, new in changes.items():
            old = {"start": START_LINES[name], "center": CENTER_LINES[name]}.get(old, old)
            assert body.count(old) == 1, (name, old)
            body = body.replace(old, new)
        text = head + f"[hands.{name}]\n" + body + sep + tail
    return text


def error(text, source="<string>") -> str:
    with pytest.raises(DesignError) as exc:
        parse_design(text, source)
    msg = str(exc.value)
    assert "\n" not in msg
    return msg


# --------------------------------------------------------------------------------------
# Independent geometry: the loop equations of the paper, written out
# --------------------------------------------------------------------------------------
def residual(hand, s, p1, p2):
    """Closure residual (m) of the paper's Eq. 1-2 (eq1) or Eq. 3-4 (eq3) at s, p1, p2 (rad)."""
    g = hand.geometry
    l1, l2, l3 = g["l1"], g["l2"], g["l3"]
    if hand.loop.name == "eq1":  # l1 (cos p1, sin p1) + l2 (cos p2, sin p2) = (s, l3)
        return np.hypot(l1 * np.cos(p1) + l2 * np.cos(p2) - s, l1 * np.sin(p1) + l2 * np.sin(p2) - l3)
    # l1 cos p1 = s + l2 cos p2 ;  l3 - l1 sin p1 = l2 sin p2
    return np.hypot(l1 * np.cos(p1) - s - l2 * np.cos(p2), l3 - l1 * np.sin(p1) - l2 * np.sin(p2))


def points(hand, s, p1):
    """(pivot, arm tip, rod pin, foot of the pivot on the rod pin's line) of a reference loop."""
    g = hand.geometry
    l1, l3 = g["l1"], g["l3"]
    if hand.loop.name == "eq1":
        return (np.array([0.0, 0.0]), l1 * np.array([math.cos(p1), math.sin(p1)]), np.array([s, l3]),
                np.array([0.0, l3]))
    return (np.array([0.0, l3]), np.array([l1 * math.cos(p1), l3 - l1 * math.sin(p1)]), np.array([s, 0.0]),
            np.array([0.0, 0.0]))


def _side(p, q, r) -> float:
    """Which side of the line p -> q the point r lies on (+1 left, -1 right)."""
    return float(np.sign((q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])))


def tip_on_the_cylinder_side(hand, s, p1) -> bool:
    """Whether the arm tip lies on the other side of the pivot-pin line than the rod pin's line ahead of
    the pin (where the rod extends to, and the pipe lies): the "crossed" assembly."""
    o, t, b, _ = points(hand, s, p1)
    ahead = b + np.array([1.0, 0.0])  # the rod pin moves along +x as the rod extends, in both loops
    return _side(o, b, t) != _side(o, b, ahead)


def quadrilateral_crosses(hand, s, p1) -> bool:
    """Whether the polygon pivot -> tip -> pin -> foot -> pivot crosses itself (its opposite sides meet)."""
    def cross(a, b, c, d):
        return _side(a, b, c) != _side(a, b, d) and _side(c, d, a) != _side(c, d, b)

    o, t, b, f = points(hand, s, p1)
    return cross(o, t, b, f) or cross(t, b, f, o)


# --------------------------------------------------------------------------------------
# branch
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["master", "positioning", "adjusting"])
def test_a_hand_given_by_its_branch_is_the_hand_given_by_its_start_angles(name, design):
    ref = design.hand(name)
    d = parse_design(edited(**{name: {"start": 'branch = "crossed"\n'}}))
    h = d.hand(name)
    assert h.geometry == ref.geometry and h.stroke == ref.stroke and h.branch == ref.branch
    assert h.declared_branch == "crossed" and not h.start_given
    # the solved start angles: within the file's rounding of the written ones, and closing the loop
    assert h.p1_start_deg == pytest.approx(ref.p1_start_deg, abs=5e-4)
    assert h.p2_start_deg == pytest.approx(ref.p2_start_deg, abs=5e-4)
    assert residual(h, h.stroke[0], *h.start_angles) < 1e-12
    s = np.linspace(*h.stroke, 9)
    a, b = h.solve_loop(s), ref.solve_loop(s)
    assert np.max(np.abs(a.p1 - b.p1)) < 1e-12 and np.max(np.abs(a.p2 - b.p2)) < 1e-12
    assert np.max(residual(h, s, a.p1, a.p2)) < 1e-12
    # the sign of the derivation names the same branch
    sign = parse_design(edited(**{name: {"start": f"branch = {ref.branch}\n"}})).hand(name)
    assert sign.p1_start_deg == h.p1_start_deg and sign.p2_start_deg == h.p2_start_deg


@pytest.mark.parametrize("name", ["master", "positioning", "adjusting"])
def test_open_and_crossed_name_the_geometry(name, design):
    """crossed: the arm tip on the other side of the pivot-pin line than the pipe's (all three reference
    hands, whose loop quadrilateral pivot, tip, pin, foot crosses itself at the stroke start); open: on
    the pipe's side; the two are the loop's two solutions."""
    ref = design.hand(name)
    # without its claw (placed for the crossed assembly) the hand loads on either branch
    head, rest = REFERENCE_TEXT.split(f"[hands.{name}]\n", 1)
    m = re.search(rf"^\[hands\.(?!{name}\.)", rest, re.M)
    body, tail = (rest[:m.start()], rest[m.start():]) if m else (rest, "")
    body = body.replace(START_LINES[name], "BRANCH\n").replace(CENTER_LINES[name], "")
    body = body.split(f"[hands.{name}.claw]")[0]
    for word, crosses in (("crossed", True), ("open", False)):
        h = parse_design(head + f"[hands.{name}]\n" + body.replace("BRANCH", f'branch = "{word}"') + tail).hand(name)
        assert (h.branch == ref.branch) == crosses
        for s in np.linspace(*h.stroke, 5):
            sol = h.solve_loop(np.array([s]))
            assert residual(h, s, sol.p1[0], sol.p2[0]) < 1e-12
            assert tip_on_the_cylinder_side(h, s, float(sol.p1[0])) == crosses, (word, s)
        assert quadrilateral_crosses(h, h.stroke[0], h.start_angles[0]) == crosses


def test_l2_edit_loads_with_branch_and_names_the_fix_without():
    text = edited(master={"l2 = 0.200": "l2 = 0.205"})
    msg = error(text, "hand.toml")
    assert msg.startswith("hands.master.p1_start/p2_start: (85.649, -17.354) deg matches no assembly branch")
    assert "run `pipeclamp design fix hand.toml` to update them" in msg and 'branch = "crossed"' in msg
    h = parse_design(edited(master={"l2 = 0.200": "l2 = 0.205", "start": 'branch = "crossed"\n'})).hand("master")
    assert h.geometry["l2"] == 0.205 and h.branch == 1
    assert residual(h, h.stroke[0], *h.start_angles) < 1e-12
    assert tip_on_the_cylinder_side(h, h.stroke[0], h.start_angles[0])
    # the arm hardly turns for a 5 mm longer coupler: the same assembly, a few degrees on
    assert 0.1 < h.p1_start_deg - 85.649 < 5.0


def test_branch_and_angles_must_agree():
    ok = parse_design(edited(master={"p1_start = 85.649": 'branch = "crossed"\np1_start = 85.649'})).hand("master")
    assert ok.start_given and ok.declared_branch == "crossed" and ok.p1_start_deg == 85.649
    msg = error(edited(master={"p1_start = 85.649": 'branch = "open"\np1_start = 85.649'}), "d.toml")
    assert msg.startswith('hands.master.branch: "open" (-1) disagrees with p1_start/p2_start = (85.649, -17.354) deg')
    assert "pipeclamp design fix d.toml" in msg
    msg = error(edited(master={"p1_start = 85.649": 'branch = "crossed"\np1_start = 86.0'}))
    assert msg.startswith('hands.master.p1_start/p2_start: (86, -17.354) deg are not on the branch "crossed" (+1)')
    msg = error(edited(master={"start": 'branch = "crossed"\np1_start = 85.649\n'}))
    assert "hands.master: missing field 'p2_start' (with branch, give both start angles or neither)" == msg
    msg = error(edited(master={"start": ""}))
    assert msg.startswith("hands.master: missing field 'p1_start' (or give the assembly branch")


@pytest.mark.parametrize("value", ['"sideways"', '"Open"', "0", "2", "true", "1.0", "[1]", '""'])
def test_a_bad_branch_is_one_line_naming_the_field_and_its_values(value):
    msg = error(edited(master={"start": f"branch = {value}\n"}))
    assert msg.startswith("hands.master.branch: must be \"open\", \"crossed\", 1 or -1"), msg


def test_words_need_a_symmetry_line():
    """The swing-cylinder example has no rod pin sliding on a line: only the sign names a branch there."""
    from conftest import ROOT

    text = (ROOT / "examples" / "swing_cylinder.toml").read_text()
    assert "p1_start = 138.437\np2_start = 38.455\n" in text
    signed = parse_design(text.replace("p1_start = 138.437\np2_start = 38.455\n", "branch = -1\n")).hand("swing")
    assert signed.p1_start_deg == pytest.approx(138.437, abs=5e-4)
    msg = error(text.replace("p1_start = 138.437\np2_start = 38.455\n", 'branch = "open"\n'))
    assert msg.startswith('hands.swing.branch: "open" needs an arm pivoted on the frame') and "give branch = 1 or -1" in msg


def test_a_loop_parameter_named_branch_stays_a_parameter():
    loop = ('\n[loops.mine]\nvectors = [{ name = "arm", length = "l1", angle = "p1" },'
            ' { name = "coupler", length = "l2", angle = "p2 + branch" }, { name = "rod", length = "s", angle = "0", sign = -1 },'
            ' { name = "offset", length = "l3", angle = "pi/2", sign = -1 }]\n')
    text = edited(master={'loop = "eq1"': 'loop = "mine"\nbranch = 0.0'}) + loop
    h = parse_design(text).hand("master")
    assert h.geometry["branch"] == 0.0 and h.declared_branch is None and h.branch == 1
    assert error(edited(text, master={"start": ""})) == "hands.master: missing field 'p1_start'"  # no branch to give


# --------------------------------------------------------------------------------------
# pipe_distance
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["master", "positioning", "adjusting"])
def test_pipe_distance_is_the_pipe_center_of_the_reference_hands(name, design):
    ref = design.hand(name)
    h = parse_design(edited(**{name: {"center": f"pipe_distance = {DISTANCES[name]}\n"}})).hand(name)
    assert h.pipe_center == ref.pipe_center  # exactly the [x, y] written
    assert h.pipe_distance == DISTANCES[name] and not h.center_given
    assert h.digest == ref.digest and h.claw == ref.claw
    # independently: on the rod pin's line, at that distance from the pivot's foot on it
    _, _, pin, foot = points(h, h.stroke[0], h.start_angles[0])
    assert h.pipe_center[1] == pytest.approx(pin[1], abs=1e-15)
    assert h.pipe_center[0] - foot[0] == pytest.approx(DISTANCES[name], abs=1e-15)
    both = parse_design(edited(**{name: {"center": CENTER_LINES[name] + f"pipe_distance = {DISTANCES[name]}\n"}}))
    assert both.hand(name).pipe_center == ref.pipe_center and both.hand(name).center_given


def test_an_l3_edit_keeps_a_pipe_given_by_its_distance():
    text = edited(master={"l3 = 0.060": "l3 = 0.065", "start": 'branch = "crossed"\n', "center": "pipe_distance = 0.305\n"})
    h = parse_design(text).hand("master")
    assert h.pipe_center == (0.305, 0.065)
    assert residual(h, h.stroke[0], *h.start_angles) < 1e-12
    # with pipe_center the edit leaves it off the moved line, and the message says what to do
    msg = error(edited(master={"l3 = 0.060": "l3 = 0.065", "start": 'branch = "crossed"\n'}), "d.toml")
    assert msg.startswith("hands.master.pipe_center: must lie on the hand's symmetry line")
    assert "run `pipeclamp design fix d.toml` to move it onto the line, or give pipe_distance = 0.305" in msg


def test_pipe_center_and_distance_must_agree():
    msg = error(edited(master={"center": CENTER_LINES["master"] + "pipe_distance = 0.31\n"}))
    assert msg.startswith("hands.master.pipe_center: [0.305, 0.06] m disagrees with pipe_distance = 0.31 m, which puts "
                          "the pipe at [0.31, 0.06] m")


@pytest.mark.parametrize("value, pattern", [
    ("nan", r"hands\.master\.pipe_distance: expected a finite number in m"),
    ('"far"', r"hands\.master\.pipe_distance: expected a finite number in m"),
    ("1e9", r"hands\.master\.pipe_distance: must be >= -1000 m and <= 1000 m"),
    ("0.05", r"hands\.master\.claw: "),  # behind a face of the open V
])
def test_bad_pipe_distances(value, pattern):
    assert re.match(pattern, error(edited(master={"center": f"pipe_distance = {value}\n"})))


def test_pipe_distance_needs_a_claw():
    text = edited(master={"center": "pipe_distance = 0.305\n"})
    text = text.replace(text[text.index("[hands.master.claw]"):text.index("[hands.positioning]")], "")
    assert error(text).startswith("hands.master.pipe_distance: given without a claw")


def test_pipe_distance_in_a_frame_of_its_own():
    """The master hand's loop turned by 30 deg and moved: pipe_distance gives the turned pipe centre,
    the foot of the pivot on the turned symmetry line plus the distance along it."""
    g, b, gb = math.radians(30.0), 0.1, math.radians(-20.0)
    loop = (
        '\n[loops.turned]\nvectors = [\n'
        '  { name = "base", length = "lb", angle = "gb" },\n'
        '  { name = "arm", length = "l1", angle = "p1 + g" },\n'
        '  { name = "coupler", length = "l2", angle = "p2 + g" },\n'
        '  { name = "rod", length = "s", angle = "g", sign = -1 },\n'
        '  { name = "offset", length = "l3", angle = "g + pi/2", sign = -1 },\n'
        '  { name = "back", length = "lb", angle = "gb", sign = -1 },\n]\n'
    )
    text = edited(master={'loop = "eq1"': f'loop = "turned"\nlb = {b!r}\ngb = {gb!r}\ng = {g!r}',
                          "start": 'branch = "crossed"\n', "center": "pipe_distance = 0.305\n"}) + loop
    h = parse_design(text).hand("master")
    ref = pipeclamp.load_design().hand("master")
    pivot = b * np.array([math.cos(gb), math.sin(gb)])
    turn = np.array([[math.cos(g), -math.sin(g)], [math.sin(g), math.cos(g)]])
    expected = pivot + turn @ np.array([0.305, 0.060])
    assert np.allclose(h.pipe_center, expected, rtol=0, atol=1e-12)
    assert h.branch == ref.branch and h.p1_start_deg == pytest.approx(ref.p1_start_deg, abs=5e-4)
    # the same centre as [x, y] loads, and agrees with the distance
    both = text.replace("pipe_distance = 0.305\n", f"pipe_distance = 0.305\npipe_center = [{h.pipe_center[0]!r}, "
                                                   f"{h.pipe_center[1]!r}]\n")
    assert parse_design(both).hand("master").pipe_center == h.pipe_center


# --------------------------------------------------------------------------------------
# Round trips and with_hand
# --------------------------------------------------------------------------------------
EDIT_PROOF = edited(master={"start": 'branch = "crossed"\n', "center": "pipe_distance = 0.305\n"},
                    adjusting={"start": "branch = -1\n"})


def test_the_given_forms_survive_to_toml_to_json_and_with_hand():
    d = parse_design(EDIT_PROOF, "e.toml")
    h = d.hand("master")
    back = parse_design(d.to_toml())
    for name in d.hands:
        a, b = d.hand(name), back.hand(name)
        assert a.to_table() == b.to_table() and a.digest == b.digest
        assert a.to_table(derived=False) == b.to_table(derived=False)
    file_table = h.to_table(derived=False)
    assert file_table["branch"] == "crossed" and file_table["pipe_distance"] == 0.305
    assert "p1_start" not in file_table and "pipe_center" not in file_table
    assert back.hand("adjusting").declared_branch == -1
    j = hand_from_json(h.to_json())
    assert j.to_table(derived=False) == file_table and j.digest == h.digest and j.pipe_center == h.pipe_center
    # a written design survives the edit that breaks one with explicit angles and centre
    edit = d.to_toml().replace("l2 = 0.2\n", "l2 = 0.205\n").replace("l3 = 0.06\n", "l3 = 0.065\n")
    assert "l2 = 0.205" in edit and "l3 = 0.065" in edit
    assert parse_design(edit).hand("master").pipe_center == (0.305, 0.065)
    new = d.with_hand("master", l2=0.205, l3=0.065).hand("master")
    assert new.declared_branch == "crossed" and new.pipe_distance == 0.305 and new.pipe_center == (0.305, 0.065)
    assert residual(new, new.stroke[0], *new.start_angles) < 1e-12
    assert new.to_table(derived=False).keys() == file_table.keys()


def test_with_hand_follows_the_edit_of_a_hand_given_explicitly(design):
    new = design.with_hand("master", l3=0.065).hand("master")  # the centre moves onto the moved line
    assert new.pipe_center == (0.305, 0.065) and new.pipe_distance is None and new.center_given
    assert residual(new, new.stroke[0], *new.start_angles) < 1e-12
    other = design.with_hand("master", branch="crossed").hand("master")
    assert other.declared_branch == "crossed" and other.start_given
    assert other.p1_start_deg == pytest.approx(85.649, abs=5e-4)
    # start angles given select the branch: a declared one goes unless given too
    d = parse_design(EDIT_PROOF)
    explicit = d.with_hand("master", p1_start=85.649, p2_start=-17.354).hand("master")
    assert explicit.declared_branch is None and explicit.start_given and explicit.p1_start_deg == 85.649
    with pytest.raises(DesignError, match=r'hands\.master\.branch: "open" \(-1\) disagrees'):
        d.with_hand("master", branch="open", p1_start=85.649, p2_start=-17.354)
    moved = d.with_hand("master", pipe_center=(0.31, 0.06)).hand("master")
    assert moved.pipe_distance is None and moved.pipe_center == (0.31, 0.06)


def test_digest_is_the_resolved_content():
    """A hand given by its branch has the digest of the hand given by exactly the solved angles (and
    one given by the rounded angles has another: they are its angles' references)."""
    h = parse_design(edited(master={"start": 'branch = "crossed"\n'})).hand("master")
    exact = parse_design(edited(master={"start": f"p1_start = {h.p1_start_deg!r}\np2_start = {h.p2_start_deg!r}\n"}))
    assert exact.hand("master").digest == h.digest
    assert pipeclamp.load_design().hand("master").digest != h.digest


# --------------------------------------------------------------------------------------
# pipeclamp design fix
# --------------------------------------------------------------------------------------
STALE = edited(master={"l2 = 0.200": "l2 = 0.205", "l3 = 0.060": "l3 = 0.065"},
               adjusting={"l1 = 0.140": "l1 = 0.142"})


def test_fix_rewrites_only_the_stale_values(tmp_path, capsys):
    f = tmp_path / "stale.toml"
    f.write_text(STALE)
    os.chmod(f, 0o640)
    assert main(["design", "fix", str(f)]) == 0
    out = capsys.readouterr().out.splitlines()
    new = f.read_text()
    h = parse_design(new).hand("master")
    # the fixed values close the loop (to the written 3 decimals) on the file's assembly
    assert residual(h, h.stroke[0], *h.start_angles) < 1e-5 and h.branch == 1
    assert h.pipe_center == (0.305, 0.065)
    a = parse_design(new).hand("adjusting")
    assert residual(a, a.stroke[0], *a.start_angles) < 1e-5 and a.branch == -1
    # one line per change: field, old and new value as written, unit
    assert out[0] == f"hands.master.p1_start: 85.649 -> {h.p1_start_deg:.3f} deg (on the branch \"crossed\" (+1), the " \
                     "nearest to the old angles)"
    assert out[1].startswith(f"hands.master.p2_start: -17.354 -> {h.p2_start_deg:.3f} deg")
    assert out[2] == ("hands.master.pipe_center: [0.305, 0.060] -> [0.305, 0.065] m (moved onto the symmetry line, "
                      "the line y = 0.065 m)")
    assert out[3].startswith("hands.adjusting.p1_start: 141.451 -> ") and out[-1] == f"updated {f}"
    # every other byte as it was: the lines differ only in those values
    old_lines, new_lines = STALE.splitlines(True), new.splitlines(True)
    assert len(old_lines) == len(new_lines)
    diff = [(o, n) for o, n in zip(old_lines, new_lines) if o != n]
    assert len(diff) == len(out) - 1
    for o, n in diff:
        key = o.split("=")[0]
        assert n.split("=")[0] == key and key.strip() in ("p1_start", "p2_start", "pipe_center")
        assert o.partition("#")[2] == n.partition("#")[2]  # the comment kept
        assert re.sub(r"[-0-9.]+", "N", o) == re.sub(r"[-0-9.]+", "N", n)  # the spacing kept
    assert stat.S_IMODE(f.stat().st_mode) == 0o640
    assert not [p for p in tmp_path.iterdir() if p.name != "stale.toml"]  # no temporary file left
    # a second run has nothing to do
    assert main(["design", "fix", str(f)]) == 0
    assert capsys.readouterr().out == "nothing to fix\n" and f.read_text() == new


def test_fix_keeps_crlf_line_ends_and_writes_out_elsewhere(tmp_path, capsys):
    f, g = tmp_path / "a.toml", tmp_path / "b.toml"
    data = STALE.replace("\n", "\r\n").encode()
    f.write_bytes(data)
    assert main(["design", "fix", str(f), "--out", str(g)]) == 0
    assert f.read_bytes() == data  # FILE untouched
    fixed = g.read_bytes()
    assert fixed.count(b"\r\n") == data.count(b"\r\n") and b"\n" not in fixed.replace(b"\r\n", b"")
    assert fixed.replace(b"\r\n", b"\n").decode() == fix_text(STALE)[0]
    assert capsys.readouterr().out.splitlines()[-1] == f"wrote {g}"


def test_fix_in_place_through_a_link_rewrites_its_target(tmp_path, capsys):
    target, link = tmp_path / "target.toml", tmp_path / "link.toml"
    target.write_text(STALE)
    link.symlink_to(target)
    assert main(["design", "fix", str(link)]) == 0
    assert link.is_symlink() and target.read_text() == fix_text(STALE)[0]
    assert capsys.readouterr().out.splitlines()[-1] == f"updated {link}"


def test_fix_takes_the_declared_branch():
    """With branch given, the stale angles are solved on it, however near the other branch they are."""
    from conftest import without_claw

    text = without_claw(edited(master={"p1_start = 85.649": 'branch = "open"\np1_start = 85.649'}), "master")
    new, edits = fix_text(text)
    h = parse_design(new).hand("master")
    assert h.branch == -1 and h.declared_branch == "open" and not tip_on_the_cylinder_side(h, h.stroke[0], h.start_angles[0])
    assert residual(h, h.stroke[0], *h.start_angles) < 1e-5
    assert [e.field for e in edits] == ["hands.master.p1_start", "hands.master.p2_start"]
    assert all(e.note == 'on the declared branch "open" (-1)' for e in edits)


def test_fix_places_pipe_center_by_pipe_distance():
    text = edited(master={"center": CENTER_LINES["master"] + "pipe_distance = 0.31\n"})
    new, edits = fix_text(text)
    assert [e.line() for e in edits] == ["hands.master.pipe_center: [0.305, 0.060] -> [0.31, 0.06] m (pipe_distance = "
                                         "0.31 m along the symmetry line, the line y = 0.06 m)"]
    assert "pipe_center = [0.31, 0.06]   # m, on the symmetry line y = l3\npipe_distance = 0.31\n" in new


def test_fix_of_a_design_that_needs_none():
    assert fix_text(REFERENCE_TEXT) == (REFERENCE_TEXT, [])
    assert fix_text(EDIT_PROOF.replace("l2 = 0.200", "l2 = 0.205")) == (EDIT_PROOF.replace("l2 = 0.200", "l2 = 0.205"), [])


def test_fix_edits_dotted_and_quoted_keys_and_multiline_arrays():
    text = STALE.replace('[hands.master]\n', '[ hands . "master" ]\n').replace(
        "pipe_center = [0.305, 0.060]   # m", "pipe_center = [\n  0.305,   # x\n  0.060,   # y\n]   # m").replace(
        "p2_start = -17.354 ", "'p2_start' = -17.354 ")
    new, edits = fix_text(text)
    assert len(edits) == 5
    assert "pipe_center = [\n  0.305,   # x\n  0.065,   # y\n]   # m" in new and "'p2_start' = -17.000" not in new
    assert parse_design(new).hand("master").pipe_center == (0.305, 0.065)


def test_fix_refuses_what_it_cannot_edit_in_place():
    """A hand written as an inline table: fix says so, and what to write by hand."""
    as_inline = REFERENCE_TEXT.replace("l2 = 0.200", "l2 = 0.205").replace("[hands.master]\n", "[hands]\nmaster = {")
    head, rest = as_inline.split("[hands]\nmaster = {", 1)
    body, sep, tail = rest.partition("\n[hands.positioning]")
    # the hand's own keys, then each of its sub-tables ([hands.master.valve], .lines, .claw) as inline tables
    parts = re.split(r"^\[hands\.master\.(\w+)\][^\n]*$", body, flags=re.M)

    def entries(chunk):
        return [ln.split("#")[0].strip() for ln in chunk.splitlines() if ln.split("#")[0].strip()]

    keys = entries(parts[0]) + [f"{name} = {{ {', '.join(entries(chunk))} }}" for name, chunk in zip(parts[1::2], parts[2::2])]
    inline_text = head + "[hands]\nmaster = { " + ", ".join(keys) + " }\n" + sep + tail
    msg = error(inline_text)
    assert "design fix" in msg
    with pytest.raises(DesignError, match=r"hands\.master\.p1_start: cannot be rewritten in place .* set it to 88\.110"):
        fix_text(inline_text)


@pytest.mark.slow
def test_cli_exit_status_and_one_line_errors(tmp_path):
    def run(*args):
        return subprocess.run([sys.executable, "-m", "pipeclamp.cli", *args], capture_output=True, text=True)

    f = tmp_path / "d.toml"
    f.write_text(edited(master={"start": 'branch = "sideways"\n'}))
    p = run("design", "fix", str(f))
    assert p.returncode == 2 and p.stdout == ""
    assert p.stderr == ('pipeclamp: error: hands.master.branch: must be "open", "crossed", 1 or -1 (the assembly '
                        "branch), got 'sideways'\n")
    # a geometry that cannot assemble over its stroke cannot be fixed: the usual line, the file kept
    bad = edited(master={"l2 = 0.200": "l2 = 0.010"})
    f.write_text(bad)
    p = run("design", "fix", str(f))
    assert p.returncode == 2 and p.stderr.count("\n") == 1 and "Traceback" not in p.stderr
    assert p.stderr.startswith("pipeclamp: error: hands.master: the length of loop vector") or "does not close" in p.stderr
    assert f.read_text() == bad
    p = run("design", "fix", str(tmp_path / "missing.toml"))
    assert p.returncode == 2 and "cannot be read" in p.stderr and p.stderr.count("\n") == 1
    p = run("design", "fix", str(f), "--out", str(tmp_path / "no" / "x.toml"))
    assert p.returncode == 2 and p.stderr.startswith("pipeclamp: error: --out") and "does not exist" in p.stderr
    p = run("design")
    assert p.returncode == 2 and p.stderr.count("\n") == 1
    f.write_text(STALE)
    os.chmod(f, 0o444)
    p = run("design", "fix", str(f))
    assert p.returncode == 2 and p.stderr.endswith("is read-only; give --out G to write the fixed design elsewhere\n")
    assert f.read_text() == STALE
    os.chmod(f, 0o644)
    p = run("design", "fix", str(f), "--quiet")
    assert p.returncode == 0 and p.stderr == "" and p.stdout.count("\n") == 6


# --------------------------------------------------------------------------------------
# The package
# --------------------------------------------------------------------------------------
#: The names pipeclamp/design.py had before the split into a package (its own and those it
#: imported from pipeclamp), each still importable from pipeclamp.design (but HandName, the str that
#: proxied a hand on results: results carry the Hand itself now).
OLD_NAMES = """BRANCH_TOLERANCE_DEG BUILTIN_LOOPS CLAWS CLAW_KINDS Claw ContactSettings Cylinder DRIVE_DEFAULTS Design
DesignError Friction Hand Hydraulics InputError LINE_TOLERANCE LoopSpec MAX_DESIGN_BYTES MAX_HANDS MAX_LOOPS
MIN_STROKE PinRadii RANGES SINGULAR_TOLERANCE STROKE_CHECK_POINTS Table1Motion Valve _CYLINDER_DRIVE _CYLINDER_KEYS
_HAND_FIXED _HAND_OPTIONAL _MECHANICS _PIN_KEYS _TABLE1_KEYS _TOP_KEYS _VALVE_KEYS _evaluate_state _hex_floats
_is_number _load_builtin_loops _named _no_unknown _number _optional_numbers _pair _parse_claw _parse_contact
_parse_cylinder_drive _parse_hand _parse_hydraulics_drive _parse_valve _table check_name default_valve design_name
hand_from_json load_design parse_design parse_loop printable reference_design_text shown shown_path write_toml""".split()


def test_every_old_name_is_importable():
    import pipeclamp.design as d

    assert [n for n in OLD_NAMES if not hasattr(d, n)] == []
    assert d.Hand is pipeclamp.Hand and d.load_design is pipeclamp.load_design


def test_import_pipeclamp_stays_light():
    code = ("import sys, pipeclamp; pipeclamp.load_design(); "
            "print(sorted(m for m in ('casadi', 'matplotlib', 'dask', 'pyarrow', 'scipy', 'sympy') if m in sys.modules))")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert p.returncode == 0 and p.stdout.strip() == "[]", p.stderr
