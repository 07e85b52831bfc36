"""Fuzzing: whatever a design file or a command line holds, the answer is a result or one clean line."""

import datetime
import json
import math
import tomllib

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, example, given, settings
from hypothesis import strategies as st

from pipeclamp.design import parse_design, reference_design_text
from pipeclamp.errors import DesignError, InputError
from pipeclamp.loop import parse_loop

from hostile import cli_inline, to_toml

REFERENCE = tomllib.loads(reference_design_text())

numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, 1e-300, -1e-300, 1e308, -1e308, 5e-324, 1e6, 1e-6, 0.12, 360.0, 1e300]),
    st.integers(min_value=-(2**63), max_value=2**63 - 1),
)
texts = st.text(max_size=30) | st.sampled_from(["", "*/ int x; /*", "$(shell touch X)", "\n", "eq1", "master", "p1",
                                                "s + l1", "1e999", "pi/0", "l1*l2"])
scalars = numbers | texts | st.booleans() | st.dates() | st.datetimes() | st.times()
values = st.recursive(scalars, lambda inner: st.lists(inner, max_size=4) | st.dictionaries(texts, inner, max_size=3),
                      max_leaves=8)


def _paths(d, prefix=()):
    for k, v in d.items():
        yield prefix + (k,)
        if isinstance(v, dict):
            yield from _paths(v, prefix + (k,))


PATHS = list(_paths(REFERENCE))


@st.composite
def mutated_designs(draw):
    data = json.loads(json.dumps(REFERENCE, default=str))  # a deep copy (no dates in the reference)
    for _ in range(draw(st.integers(1, 3))):
        path = draw(st.sampled_from(PATHS))
        parent = data
        for k in path[:-1]:
            parent = parent.get(k) if isinstance(parent, dict) else None
            if not isinstance(parent, dict):
                break
        if not isinstance(parent, dict):
            continue
        action = draw(st.sampled_from(["set", "delete", "add"]))
        if action == "set":
            parent[path[-1]] = draw(values)
        elif action == "delete":
            parent.pop(path[-1], None)
        else:
            parent[draw(texts)] = draw(values)
    return data


def _check_design(text):
    try:
        design = parse_design(text, "fuzz.toml")
    except DesignError as exc:
        msg = str(exc)
        assert msg and "\n" not in msg and len(msg) < 600, msg
        return
    for h in design:  # a design that loads evaluates to finite numbers or a clean error
        try:
            st_ = h.state(np.linspace(*h.stroke, 5), sdot=0.01, sddot=0.1, moment=0.5)
        except InputError as exc:
            assert "\n" not in str(exc)
            continue
        for k in ("phi1", "phi2", "dphi1", "ddphi1", "force"):
            assert np.all(np.isfinite(getattr(st_, k)))


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mutated_designs())
@pytest.mark.slow
def test_mutated_design_files(data):
    try:
        text = to_toml(data)
        tomllib.loads(text)
    except (TypeError, tomllib.TOMLDecodeError):
        assume(False)  # not a TOML document: the TOML parser's business, tested elsewhere
    _check_design(text)


expr_tokens = st.sampled_from(["s", "p1", "p2", "pi", "l1", "l2", "x", "2", "0.5", "1e3", "1e999", "+", "-", "*", "/", "(",
                               ")", " ", "**", "e", "٣", "\t", "0", ".", "1.", ".5e-3"])
expressions = st.lists(expr_tokens, min_size=0, max_size=8).map("".join) | st.floats() | st.integers() | texts


@settings(max_examples=200, deadline=None)
@given(st.lists(st.fixed_dictionaries({"length": expressions, "angle": expressions},
                                      optional={"sign": st.sampled_from([1, -1, 0, 2, True, 1.0, "1"]),
                                                "name": texts}), min_size=0, max_size=6),
       st.one_of(st.none(), texts))
def test_loop_descriptions(vectors, description):
    table = {"vectors": vectors}
    if description is not None:
        table["description"] = description
    try:
        spec = parse_loop("fuzz", table)
    except DesignError as exc:
        assert "\n" not in str(exc)
        return
    assert len(spec.unknown_vectors) == 2
    for v in spec.vectors:
        assert all(math.isfinite(c) for _, c in v.length.coefficients + v.angle.coefficients)


# ---- command lines -------------------------------------------------------------------------------
option_values = st.one_of(
    st.sampled_from(["0", "-0", "1", "-1", "0.22", "0.205", "1e-3", "-1e5", "1e5", "1e200", "-1e200", "1e400", "inf", "-inf",
                     "nan", "", "abc", "0x10", "1_000", "2", "3", "table1", "table1-smooth", "multibody", "equivalent",
                     "force", "profile", "time", "energy", "jerk", "mix", "time=1", "time=1,jerk=0.1", "master",
                     "positioning", "adjusting", "-", "--", "--json"]),
    st.floats(allow_nan=False, allow_infinity=False).map(repr),
)
COMMANDS = {
    "eval": (["master", "positioning", "adjusting", "nohand"],
             ["--s", "--sdot", "--sddot", "--moment", "--model"], ["--json", "--no-friction"]),
    "hands": ([], [], ["--json"]),
    "simulate": (["master", "positioning", "adjusting"],
                 ["--profile", "--ramp", "--moment", "--drive", "--force", "--duration", "--dt"], ["--json", "--all"]),
    "optimize": (["master", "positioning", "adjusting"],
                 ["--from", "--to", "--force-max", "--force-min", "--speed-max", "--speed-min", "--accel-max", "--moment",
                  "--intervals", "--end-arm-speed", "--objective", "--weights"], ["--json", "--sequence"]),
}


@st.composite
def command_lines(draw):
    cmd = draw(st.sampled_from(sorted(COMMANDS)))
    hands, opts, flags = COMMANDS[cmd]
    argv = [cmd]
    if hands and draw(st.booleans()):
        argv.append(draw(st.sampled_from(hands)))
    for _ in range(draw(st.integers(0, 4))):
        if opts and draw(st.integers(0, 3)):
            o = draw(st.sampled_from(opts))
            v = draw(option_values)
            argv += [f"{o}={v}"] if draw(st.booleans()) else [o, v]
        elif flags:
            argv.append(draw(st.sampled_from(flags)))
    return argv


def _cheap(argv) -> bool:
    """Leave out what is slow by design (a fuzzer should not wait for long optimizations)."""
    text = " ".join(argv)
    if "optimize" in argv and any(o in text for o in ("energy", "jerk", "mix", "--sequence", "multibody")):
        return False
    return not ("--dt" in text and "--drive" in text)


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(command_lines())
@example(["eval", "master", "--s=--"])  # argparse's empty list for an option of one value
@pytest.mark.slow
def test_command_lines(argv):
    assume(_cheap(argv))
    code, out, err = cli_inline(argv)
    assert code in (0, 2, 3, 4), (argv, code, err)
    assert "Traceback" not in err and "internal error" not in err, (argv, err)
    if code != 0:
        lines = err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("pipeclamp"), (argv, err)
    if code == 0 and "--json" in argv and out.strip().startswith(("{", "[")):
        json.loads(out)
        assert "NaN" not in out and "Infinity" not in out


def test_dates_everywhere_are_refused():
    """Every number and string of the reference design replaced by a date, one by one."""
    for path in PATHS:
        data = json.loads(json.dumps(REFERENCE))
        parent = data
        for k in path[:-1]:
            parent = parent[k]
        if isinstance(parent[path[-1]], dict):
            continue
        parent[path[-1]] = datetime.date(1979, 5, 27)
        _check_design(to_toml(data))
