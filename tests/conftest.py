"""Shared fixtures. Custom loop types are derived into a per-session cache folder."""

import os
import tempfile
from pathlib import Path

import pytest

os.environ.setdefault("PIPECLAMP_CACHE", tempfile.mkdtemp(prefix="pipeclamp-cache-"))

import pipeclamp  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
REFERENCE_TEXT = pipeclamp.design.reference_design_text()


@pytest.fixture(scope="session")
def design():
    return pipeclamp.load_design()


@pytest.fixture(scope="session", params=["master", "positioning", "adjusting"])
def hand(request, design):
    return design.hand(request.param)


def replace_in_reference(old: str, new: str) -> str:
    """The reference design text with one exact line fragment replaced (it must occur once)."""
    assert REFERENCE_TEXT.count(old) == 1, old
    return REFERENCE_TEXT.replace(old, new)


def without_claw(text: str, hand: str) -> str:
    """A design text without the claw table and pipe_center of ``hand`` (for loops in other frames)."""
    out, section = [], None
    for line in text.splitlines(keepends=True):
        if line.startswith("["):
            section = line.split("]")[0].strip("[")
        if section == f"hands.{hand}.claw" or (section == f"hands.{hand}" and line.startswith("pipe_center")):
            continue
        out.append(line)
    return "".join(out)


def start_angles_deg(loop, geometry, s0, branch):
    """Start angles (deg) of a loop at s0 on a branch, from the plain numpy solution."""
    import math

    import numpy as np

    sol = pipeclamp.design.BUILTIN_LOOPS[loop].solve(np.array([s0]), geometry, branch)
    return math.degrees(float(sol.p1[0])), math.degrees(float(sol.p2[0]))


def single_hand_design(loop="eq1", geometry=None, stroke=(0.2, 0.2416), start=None, branch=1, name="h", mech=None):
    """TOML text of a design with one hand; start angles computed on ``branch`` unless given."""
    geometry = geometry or {"l1": 0.12, "l2": 0.2, "l3": 0.06}
    if start is None:
        start = start_angles_deg(loop, geometry, stroke[0], branch)
    m = {"m1": 8.0, "c1": 0.1, "J1": 0.12, "m2": 1.5, "J2": 0.0055, "m_rod": 5.0}
    m.update(mech or {})
    geo = "\n".join(f"{k} = {v!r}" for k, v in geometry.items())
    mech_text = "\n".join(f"{k} = {v!r}" for k, v in m.items())
    return f"""
[hydraulics]
supply_pressure = 16.0e6
return_pressure = 0.0

[friction]
static = 0.5
dynamic = 0.3
stiction_velocity = 1.0e-3

[hands.{name}]
loop = "{loop}"
{geo}
stroke = [{stroke[0]!r}, {stroke[1]!r}]
p1_start = {start[0]!r}
p2_start = {start[1]!r}
{mech_text}
pin_radius = {{ pivot = 0.015, arm_coupler = 0.012, coupler_rod = 0.012 }}
cylinder = {{ bore = 0.100, rod = 0.045 }}
"""
