"""The C library's entry points against hostile arguments (issue 25): NULL pointers, n = 0, leading
dimensions smaller than the count, increments that overflow, NaN and infinite inputs, large but
finite inputs, states outside the stroke. Each returns the documented code (pipeclamp.h,
pipeclamp_drive.h) and leaves its outputs untouched on an error; a finite input never gives
PIPECLAMP_E_NOT_FINITE. The library is the generated one, compiled with the strict flags."""

from __future__ import annotations

import ctypes
import shutil

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pipeclamp.compiled import build_folder, compiler
from pipeclamp.drive.plant import Plant

from hostile import ROOT

OK, E_NOT_FINITE, E_STROKE, E_NO_CLOSURE, E_PARAM, E_RANGE, E_SOLVER = 0, -1, -2, -3, -4, -5, -6
D = ctypes.c_double
P = ctypes.POINTER(D)
SZ = ctypes.c_size_t
SENTINEL = 12345.0
SIZE_MAX = 2 ** (8 * ctypes.sizeof(SZ)) - 1

pytestmark = pytest.mark.skipif(compiler()[0] is None, reason="no C compiler")


@pytest.fixture(scope="module")
def lib(tmp_path_factory):
    folder = tmp_path_factory.mktemp("centry")
    for f in (ROOT / "generated" / "c").iterdir():
        if f.is_file():
            shutil.copy(f, folder / f.name)
    build_folder(folder, force=True)
    return ctypes.CDLL(str(folder / "libpipeclamp.so"))


def _fn(lib, name, argtypes):
    f = getattr(lib, name)
    f.argtypes, f.restype = argtypes, ctypes.c_int
    return f


def _buf(n):
    return np.full(n, SENTINEL)


def _p(a):
    return None if a is None else a.ctypes.data_as(P)


def _full_n(lib) -> int:
    out = _buf(64)
    f = _fn(lib, "pipeclamp_master_eval_full", [D, D, D, D, P])
    assert f(0.22, 0.0, 0.0, 0.0, _p(out)) == OK
    return int(np.count_nonzero(out != SENTINEL))


EVAL_N = [SZ, P, SZ, P, SZ, P, SZ, P, SZ, P, SZ, ctypes.POINTER(SZ)]


def test_eval_n_refuses_a_leading_dimension_below_the_count(lib):
    """ld < n would write the outputs of different points over each other: PIPECLAMP_E_PARAM, nothing written."""
    f = _fn(lib, "pipeclamp_master_eval_n", EVAL_N)
    nf = _full_n(lib)
    n = 5
    s = np.linspace(0.21, 0.23, n)
    z = np.zeros(n)
    out = _buf(nf * n)
    assert f(n, _p(s), 1, _p(z), 1, _p(z), 1, _p(z), 1, _p(out), n - 1, None) == E_PARAM
    assert np.all(out == SENTINEL)
    # ld = n: every point's outputs where the header says, equal to pipeclamp_master_eval_full's
    assert f(n, _p(s), 1, _p(z), 1, _p(z), 1, _p(z), 1, _p(out), n, None) == OK
    one = _fn(lib, "pipeclamp_master_eval_full", [D, D, D, D, P])
    for i in range(n):
        b = _buf(nf)
        assert one(s[i], 0.0, 0.0, 0.0, _p(b)) == OK
        np.testing.assert_array_equal(out[i::n][:nf], b[:nf])


def test_eval_n_null_arrays_zero_count_and_overflowing_increments(lib):
    f = _fn(lib, "pipeclamp_master_eval_n", EVAL_N)
    nf = _full_n(lib)
    s, z, out = np.full(3, 0.22), np.zeros(3), _buf(3 * nf)
    for k in range(5):  # each array NULL in turn
        args = [_p(s), _p(z), _p(z), _p(z), _p(out)]
        args[k] = None
        assert f(3, args[0], 1, args[1], 1, args[2], 1, args[3], 1, args[4], 3, None) == E_PARAM
    assert f(0, None, 1, None, 1, None, 1, None, 1, None, 0, None) == OK  # nothing to do, nothing read
    assert f(3, _p(s), SIZE_MAX // 2, _p(z), 1, _p(z), 1, _p(z), 1, _p(out), 3, None) == E_PARAM
    assert f(3, _p(s), 1, _p(z), 1, _p(z), 1, _p(z), 1, _p(out), SIZE_MAX // 4, None) == E_PARAM
    assert np.all(out == SENTINEL)
    # an increment of 0 repeats one value; a point outside the stroke: its code and index, the ones before written
    bad = np.array([0.22, 0.22, 5.0])
    failed = SZ(99)
    assert f(3, _p(bad), 1, _p(z), 0, _p(z), 0, _p(z), 0, _p(out), 3, ctypes.byref(failed)) == E_STROKE
    assert failed.value == 2 and out[0] != SENTINEL and out[2] == SENTINEL


def test_eval_and_parametric_refuse_null_outputs(lib):
    assert _fn(lib, "pipeclamp_master_eval", [D, D, D, D, P])(0.22, 0, 0, 0, None) == E_PARAM
    assert _fn(lib, "pipeclamp_master_eval_full", [D, D, D, D, P])(0.22, 0, 0, 0, None) == E_PARAM
    par = _fn(lib, "pipeclamp_eq1_eval_parametric", [P, D, D, D, D, P])
    params = _buf(64)
    _fn(lib, "pipeclamp_master_params", [P])
    lib.pipeclamp_master_params(_p(params))
    out = _buf(64)
    assert par(None, 0.22, 0, 0, 0, _p(out)) == E_PARAM
    assert par(_p(params), 0.22, 0, 0, 0, None) == E_PARAM
    assert par(_p(params), 0.22, 0, 0, 0, _p(out)) == OK
    pn = _fn(lib, "pipeclamp_eq1_eval_parametric_n", [P] + EVAL_N)
    s, z = np.full(2, 0.22), np.zeros(2)
    assert pn(None, 2, _p(s), 1, _p(z), 1, _p(z), 1, _p(z), 1, _p(out), 2, None) == E_PARAM
    assert pn(_p(params), 2, _p(s), 1, _p(z), 1, _p(z), 1, _p(z), 1, _p(out), 1, None) == E_PARAM


@pytest.fixture(scope="module")
def drive(lib, design):
    plant = Plant(design.hand("master"))
    params = np.ascontiguousarray(plant.params, dtype=float)
    nx = len(plant.initial_state())
    fns = {
        "rhs": _fn(lib, "pipeclamp_master_drive_rhs", [P, P, P, P, P]),
        "jac": _fn(lib, "pipeclamp_master_drive_jacobian", [P, P, P, P, P]),
        "step": _fn(lib, "pipeclamp_master_drive_step", [P, P, P, D, ctypes.c_int, P, P]),
        "ff": _fn(lib, "pipeclamp_master_drive_feedforward", [P, D, D, D, D, P]),
        "om": _fn(lib, "pipeclamp_master_drive_omega_h", [P, D, P]),
        "init": _fn(lib, "pipeclamp_master_drive_init", [P, D, D, P]),
    }
    return plant, params, nx, fns


def test_drive_rhs_of_a_large_finite_speed_is_a_result_or_e_range(drive):
    """A finite state never gives PIPECLAMP_E_NOT_FINITE: a speed whose square overflows is E_RANGE."""
    plant, params, nx, f = drive
    x0 = plant.initial_state()
    xdot = _buf(nx)
    inp = np.array([0.5, 0.0])
    codes = {}
    for v in (1.0, 1e3, 1e100, 1e160, 1e200, 1e300, -1e300, 1.7e308):
        x = x0.copy()
        x[1] = v
        rc = f["rhs"](_p(params), _p(x), _p(inp), _p(xdot), None)
        codes[v] = rc
        assert rc in (OK, E_RANGE), (v, rc)
        if rc != OK:
            assert np.all(xdot == SENTINEL)
        xdot[:] = SENTINEL
    assert codes[1.0] == OK and codes[1e300] == E_RANGE
    bad = x0.copy()
    bad[1] = np.nan
    assert f["rhs"](_p(params), _p(bad), _p(inp), _p(xdot), None) == E_NOT_FINITE
    assert f["rhs"](None, _p(x0), _p(inp), _p(xdot), None) == E_PARAM
    assert f["rhs"](_p(params), None, _p(inp), _p(xdot), None) == E_PARAM
    assert f["rhs"](_p(params), _p(x0), None, _p(xdot), None) == E_PARAM
    assert f["rhs"](_p(params), _p(x0), _p(inp), None, None) == E_PARAM
    a = _buf(nx * nx)
    x = x0.copy()
    x[1] = 1e300
    assert f["jac"](_p(params), _p(x), _p(inp), _p(a), None) in (OK, E_RANGE)
    assert f["jac"](_p(params), _p(x0), _p(inp), None, None) == E_PARAM


def test_drive_feedforward_refuses_s_outside_the_stroke(drive):
    plant, params, nx, f = drive
    s0, s1 = plant.hand.stroke
    out = _buf(8)
    assert f["ff"](_p(params), 5.0, 0.0, 0.0, 0.0, _p(out)) == E_STROKE
    assert f["ff"](_p(params), s0 - 1e-6, 0.0, 0.0, 0.0, _p(out)) == E_STROKE
    assert np.all(out == SENTINEL)
    for s in (s0, s1, s1 + 1e-13, 0.5 * (s0 + s1)):  # the ends, within the documented tolerance
        assert f["ff"](_p(params), s, 0.01, 0.0, 0.0, _p(out)) == OK
    assert f["ff"](None, s0, 0.0, 0.0, 0.0, _p(out)) == E_PARAM
    assert f["ff"](_p(params), s0, 0.0, 0.0, 0.0, None) == E_PARAM
    assert f["ff"](_p(params), s0, np.inf, 0.0, 0.0, _p(out)) == E_NOT_FINITE


def test_drive_step_omega_init_arguments(drive):
    plant, params, nx, f = drive
    x0 = plant.initial_state()
    inp = np.array([0.5, 0.0])
    xn = _buf(nx)
    assert f["step"](_p(params), _p(x0), _p(inp), 1e-3, 1_000_001, _p(xn), None) == E_PARAM
    assert f["step"](_p(params), _p(x0), _p(inp), 1e-3, -3, _p(xn), None) == E_PARAM
    assert f["step"](_p(params), _p(x0), _p(inp), 1e-3, 1, None, None) == E_PARAM
    assert f["step"](_p(params), _p(x0), _p(inp), np.nan, 1, _p(xn), None) == E_NOT_FINITE
    assert np.all(xn == SENTINEL)
    assert f["step"](_p(params), _p(x0), _p(inp), 1e-3, 10, _p(xn), None) == OK
    om = _buf(4)
    assert f["om"](None, 0.22, _p(om)) == E_PARAM and f["om"](_p(params), 0.22, None) == E_PARAM
    assert f["init"](None, 0.22, 0.0, _p(xn)) == E_PARAM and f["init"](_p(params), 0.22, 0.0, None) == E_PARAM
    assert f["init"](_p(params), 5.0, 0.0, _p(xn)) == E_STROKE


FINITE = st.floats(allow_nan=False, allow_infinity=False, width=64)
ANY = st.one_of(FINITE, st.sampled_from([np.nan, np.inf, -np.inf, 0.0, -0.0, 1e308, -1e308, 5e-324]))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(s=ANY, sdot=ANY, sddot=ANY, moment=ANY)
def test_fuzz_eval_and_feedforward(lib, drive, s, sdot, sddot, moment):
    """Any four doubles: a documented code; finite inputs never E_NOT_FINITE; outputs untouched on an
    error and finite on success."""
    finite = all(np.isfinite([s, sdot, sddot, moment]))
    out = _buf(64)
    rc = _fn(lib, "pipeclamp_master_eval_full", [D, D, D, D, P])(s, sdot, sddot, moment, _p(out))
    assert rc in (OK, E_NOT_FINITE, E_STROKE, E_RANGE)
    assert (rc == E_NOT_FINITE) == (not finite)
    changed = out != SENTINEL
    assert np.all(np.isfinite(out[changed])) if rc == OK else not changed.any()
    plant, params, nx, f = drive
    out = _buf(8)
    rc = f["ff"](_p(params), s, sdot, sddot, moment, _p(out))
    assert rc in (OK, E_NOT_FINITE, E_STROKE, E_RANGE)
    assert (rc == E_NOT_FINITE) == (not finite)
    assert (out != SENTINEL).any() if rc == OK else np.all(out == SENTINEL)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_fuzz_drive_rhs(drive, data):
    plant, params, nx, f = drive
    x = np.array(data.draw(st.lists(ANY, min_size=nx, max_size=nx)))
    inp = np.array(data.draw(st.lists(ANY, min_size=2, max_size=2)))
    xdot = _buf(nx)
    rc = f["rhs"](_p(params), _p(x), _p(inp), _p(xdot), None)
    finite = bool(np.all(np.isfinite(x)) and np.all(np.isfinite(inp)))
    assert rc in (OK, E_NOT_FINITE, E_RANGE)
    assert (rc == E_NOT_FINITE) == (not finite)
    assert np.all(np.isfinite(xdot)) if rc == OK else np.all(xdot == SENTINEL)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(n=st.integers(0, 6), ld=st.integers(0, 8), inc=st.sampled_from([0, 1, 2, SIZE_MAX // 3]))
def test_fuzz_eval_n_shapes(lib, n, ld, inc):
    """Counts, leading dimensions and increments: E_PARAM exactly when the header says, before any write."""
    f = _fn(lib, "pipeclamp_master_eval_n", EVAL_N)
    nf = _full_n(lib)
    s = np.full(max(1, 2 * n), 0.22)
    z = np.zeros_like(s)
    out = _buf(nf * max(ld, 1) + 8)
    rc = f(n, _p(s), inc, _p(z), 1, _p(z), 1, _p(z), 1, _p(out), ld, None)
    if n == 0:
        assert rc == OK and np.all(out == SENTINEL)
    elif ld < n or (inc > 2 and n > 1):
        assert rc == E_PARAM and np.all(out == SENTINEL)
    else:
        assert rc == OK
