"""The sweep's C batch entry (kernels written out and inlined, angles compared without atan2, designs
in blocks) against independent computations of the master hand's loop (Eq. 1-2): the triangle
O-A-B in numpy (law of cosines) and in 50-digit arithmetic (mpmath)."""

import math

import mpmath
import numpy as np
import pytest

import pipeclamp
from pipeclamp.study.engine import run
from pipeclamp.study.sweep import plan

GOLDEN = (math.sqrt(5) - 1) / 2


def _tan(l1, l2, l3, s):
    c = (s * s + l3 * l3 - l1 * l1 - l2 * l2) / (2 * l1 * l2)
    return np.sqrt(np.maximum(1 - c * c, 0.0)) / np.abs(c)


def _phi1(l1, l2, l3, s, sign):
    d = np.sqrt(s * s + l3 * l3)
    return np.arctan2(l3, s) - sign * np.arccos((l1 * l1 + d * d - l2 * l2) / (2 * l1 * d))


@pytest.fixture(scope="module")
def swept():
    design = pipeclamp.load_design()
    # 7 x 6 x 5 designs, some (short l2) that do not close: a block of 16 mixes valid and invalid designs
    p = plan(design, "master", ["l1=0.10:0.14:7", "l2=0.14:0.22:6", "l3=0.04:0.08:5"],
             metrics=["swing", "min_transmission_angle"], points=101)
    return design, p, run(p.study, chunk=37)  # chunks that are not multiples of the block


def test_swing_and_least_angle_equal_a_numpy_computation_of_the_triangle(swept):
    design, p, c = swept
    h = design.hand("master")
    s0, s1 = h.stroke
    ok = np.asarray(c["assembles"], dtype=bool)
    assert 0 < ok.sum() < ok.size
    l1, l2, l3 = (np.asarray(c[f"{k}_m"], dtype=float)[ok] for k in ("l1", "l2", "l3"))
    n = l1.size
    # the branch: the solution whose phi1 at the stroke start is the row's p1_start
    p1_start = np.radians(np.asarray(c["p1_start_deg"], dtype=float)[ok])
    sign = np.where(np.abs(_phi1(l1, l2, l3, np.full(n, s0), 1.0) - p1_start) < 1e-9, 1.0, -1.0)
    swing = np.abs(_phi1(l1, l2, l3, np.full(n, s1), sign) - _phi1(l1, l2, l3, np.full(n, s0), sign))
    np.testing.assert_allclose(np.radians(c["swing_deg"][ok]), swing, rtol=1e-12)
    # the grid's least angle refined by 40 golden-section steps, as pipeclamp_sweep.h states it
    m = 101
    step = (s1 - s0) / (m - 1)
    s = np.arange(m) * step + s0
    s[-1] = s1
    tn = _tan(l1[:, None], l2[:, None], l3[:, None], s[None, :])
    j = np.argmin(tn, axis=1)
    least, at = tn[np.arange(n), j], s[j]
    lo = np.where(j > 0, (j - 1) * step + s0, s0)
    hi = np.where(j + 2 < m, (j + 1) * step + s0, s1)
    a, b = hi - GOLDEN * (hi - lo), lo + GOLDEN * (hi - lo)
    fa, fb = _tan(l1, l2, l3, a), _tan(l1, l2, l3, b)
    for _ in range(40):
        left = fa < fb
        hi, lo = np.where(left, b, hi), np.where(left, lo, a)
        a, b = np.where(left, hi - GOLDEN * (hi - lo), b), np.where(left, a, lo + GOLDEN * (hi - lo))
        new = _tan(l1, l2, l3, np.where(left, a, b))
        fa, fb = np.where(left, new, fb), np.where(left, fa, new)
    for f, x in ((fa, a), (fb, b)):
        better = f < least
        least, at = np.where(better, f, least), np.where(better, x, at)
    np.testing.assert_allclose(np.radians(c["min_transmission_angle_deg"][ok]), np.arctan(least), rtol=1e-12)
    np.testing.assert_allclose(c["min_transmission_angle_at_m"][ok], at, rtol=1e-12)


def test_least_angle_against_50_digit_arithmetic(swept):
    """The true least angle over the stroke (mpmath: the angle of the triangle, minimized by golden
    section at 50 digits) is what the sweep refines to: 1e-12 of it."""
    design, p, c = swept
    s0, s1 = design.hand("master").stroke
    mpmath.mp.dps = 50
    ok = np.nonzero(np.asarray(c["assembles"], dtype=bool))[0]
    for i in ok[:: max(1, len(ok) // 4)][:4]:
        l1, l2, l3 = (mpmath.mpf(repr(float(c[f"{k}_m"][i]))) for k in ("l1", "l2", "l3"))

        def angle(s):
            cos = (s * s + l3 * l3 - l1 * l1 - l2 * l2) / (2 * l1 * l2)
            return mpmath.atan2(mpmath.sqrt(1 - cos * cos), abs(cos))

        # the sweep's bracket holds the minimum: refine there at high precision
        at = mpmath.mpf(repr(float(c["min_transmission_angle_at_m"][i])))
        step = (mpmath.mpf(repr(s1)) - mpmath.mpf(repr(s0))) / 100
        lo, hi = max(at - step, mpmath.mpf(repr(s0))), min(at + step, mpmath.mpf(repr(s1)))
        g = (mpmath.sqrt(5) - 1) / 2
        for _ in range(200):
            a, b = hi - g * (hi - lo), lo + g * (hi - lo)
            if angle(a) < angle(b):
                hi = b
            else:
                lo = a
        true = min(angle(lo), angle(mpmath.mpf(repr(s0))), angle(mpmath.mpf(repr(s1))))
        got = math.radians(float(c["min_transmission_angle_deg"][i]))
        assert abs(got - float(true)) <= 1e-12 * float(true), (i, got, float(true))


@pytest.mark.parametrize("hand, vary", [("master", ["l1=0.10:0.14:7", "l2=0.14:0.22:6"]),
                                        ("adjusting", ["l1=0.9:1.3:6", "l2=0.5:1.2:7"])])
def test_a_design_in_a_block_is_computed_as_alone(hand, vary):
    """The C sweep runs 16 designs side by side (one vector of several designs per operation, the
    designs beyond the last of a block filled in): each design's reason and outputs are bit for bit
    those of the same design swept alone, whatever its neighbours (valid, invalid, a parameter out of
    range) and its place in a block."""
    from pipeclamp.study.engine import study_design
    from pipeclamp.study.fields import hand_fields
    from pipeclamp.study.rows import Rows

    design = pipeclamp.load_design()
    p = plan(design, hand, vary, metrics=["swing", "min_transmission_angle"], points=101)
    d = study_design(p.study)
    n = p.study.rows
    r = Rows(d, hand, hand_fields(d, hand), p.study.space.values(0, n, None), n, 101)
    params = r.params.copy()
    params[5, 0] = np.nan  # a parameter out of range amid the block
    stroke = np.column_stack([r["stroke.0"], r["stroke.1"]])
    codes, out = r.batch.sweep(params, stroke, 101)
    assert len(set(codes.tolist())) >= 2, codes  # the blocks mix reasons
    for i in range(n):
        c1, o1 = r.batch.sweep(params[i:i + 1], stroke[i:i + 1], 101)
        assert c1[0] == codes[i]
        assert np.array_equal(o1[:, 0], out[:, i], equal_nan=True), i
    # the same designs shifted by 5 places within their blocks
    codes2, out2 = r.batch.sweep(np.vstack([params[:5], params]), np.vstack([stroke[:5], stroke]), 101)
    assert np.array_equal(codes2[5:], codes) and np.array_equal(out2[:, 5:], out, equal_nan=True)
