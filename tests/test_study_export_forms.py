"""A design file written from a study row keeps the forms of the base design's hand: ``branch`` and
``pipe_distance`` survive, so that the exported file survives an edit of its geometry too."""

import subprocess
import sys

from conftest import ROOT


def _forms_design(tmp_path):
    text = (ROOT / "src/pipeclamp/data/reference.toml").read_text()
    for old, new in (("p1_start = 85.649 ", 'branch = "crossed"  '), ("p2_start = -17.354 ", ""),
                     ("pipe_center = [0.305, 0.060]", "pipe_distance = 0.305")):
        assert old in text
        text = text.replace(old, new, 1)
    p = tmp_path / "forms.toml"
    p.write_text(text)
    return p


def _master(text):
    return text[text.index("[hands.master]"):text.index("[hands.positioning]")]


def test_an_exported_row_keeps_branch_and_pipe_distance(tmp_path):
    from pipeclamp.design import load_design

    design = _forms_design(tmp_path)
    out = tmp_path / "best.toml"
    p = subprocess.run([sys.executable, "-m", "pipeclamp.cli", "sweep", "master", "--design", str(design),
                        "--vary", "l3=0.05:0.07:3", "--export-design", "2", "--out", str(out)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    hand_text = _master(out.read_text())
    assert 'branch = "crossed"' in hand_text and "pipe_distance = 0.305" in hand_text
    assert "p1_start" not in hand_text and "pipe_center" not in hand_text
    h = load_design(out).hand("master")
    assert abs(h.geometry["l3"] - 0.07) < 1e-15
    # the same angles and centre as the base design's forms give at that geometry, independently solved
    ref = load_design(design).with_hand("master", l3=0.07).hand("master")
    assert abs(h.p1_start_deg - ref.p1_start_deg) < 1e-12 and h.pipe_center == ref.pipe_center
    assert abs(h.pipe_center[1] - 0.07) < 1e-12  # on the moved symmetry line y = l3
    # and the exported file survives an edit of l2, as the base design does
    edited = tmp_path / "edited.toml"
    edited.write_text(out.read_text().replace("l2 = 0.2\n", "l2 = 0.205\n", 1))
    assert load_design(edited).hand("master").geometry["l2"] == 0.205


def test_a_row_with_explicit_angles_keeps_them(tmp_path):
    from pipeclamp.design import load_design

    out = tmp_path / "best.toml"
    p = subprocess.run([sys.executable, "-m", "pipeclamp.cli", "sweep", "master", "--vary", "l3=0.05:0.07:3",
                        "--export-design", "1", "--out", str(out)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    hand_text = _master(out.read_text())
    assert "p1_start" in hand_text and "pipe_center" in hand_text and "branch" not in hand_text
    assert abs(load_design(out).hand("master").geometry["l3"] - 0.06) < 1e-15
