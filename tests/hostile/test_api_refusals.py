"""The Python API refuses bad values with InputError, one line, as the command line does (issue 25):
numbers that are not real numbers, out-of-range run options, malformed hand JSON, results that cannot
be written. Nothing is written by a refused call."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

from pipeclamp.errors import InputError
from pipeclamp.numeric import real_array, real_number


NOT_REAL = [
    np.array([0.22 + 1j]), 0.22 + 0j, np.array(["2026-01-01"], dtype="datetime64[D]"), np.timedelta64(1, "s"),
    True, np.array([True, False]), np.bool_(True), "0.22", b"0.22", np.array(["0.22"]), None,
    np.array([0.22, None], dtype=object), np.array([0.22, "x"], dtype=object), [[0.22], [0.22, 0.23]], {"s": 0.22},
]


@pytest.mark.parametrize("bad", NOT_REAL, ids=lambda v: type(v).__name__ + ":" + repr(v)[:20])
def test_hand_state_takes_real_numbers_only(design, bad):
    h = design.hand("master")
    for kw in ("s", "sdot", "sddot", "moment"):
        args = {"s": 0.22, "sdot": 0.0, "sddot": 0.0, "moment": 0.0, kw: bad}
        with pytest.raises(InputError) as exc:
            h.state(**args)
        assert str(exc.value).startswith(f"{kw}: ") and "\n" not in str(exc.value)


def test_real_numbers_of_every_kind_are_taken(design):
    from fractions import Fraction

    h = design.hand("master")
    ref = h.state(0.22, 0.01).force
    for s in (np.float32(0.22), np.array([0.22]), [0.22], np.array([0.22], dtype=object), Fraction(22, 100)):
        got = h.state(s, 0.01).force
        assert np.allclose(got, ref, rtol=1e-6)  # float32 rounds 0.22
    assert real_array(np.int64(3), "x", "m") == 3.0
    assert real_number(2, "x", "m", low=0, low_open=True) == 2.0
    with pytest.raises(InputError, match=r"x: must be > 0 m, got 0\.0"):
        real_number(0, "x", "m", low=0, low_open=True)
    with pytest.raises(InputError, match=r"x: must be a finite number in m, got inf at index 1"):
        real_array([1.0, float("inf")], "x", "m")
    with pytest.raises(InputError, match="within the range of a double"):
        real_array(np.array([10 ** 400], dtype=object), "x", "m")


@pytest.mark.parametrize("kwargs, pattern", [
    (dict(s0=1.0), r"^s0: 1\.0 m is outside the stroke"),
    (dict(s0=float("nan")), r"^s0: must be a finite number in m"),
    (dict(s0=True), r"^s0: expected a real number in m, got a boolean"),
    (dict(duration=1e9), r"^duration: 1e\+09 s is longer than the 600 s"),
    (dict(dt=0.0), r"^dt: must be a finite number > 0 s"),
    (dict(moment=float("nan")), r"^moment: must be a finite number in N\*m"),
])
def test_simulate_valve_refusals(design, kwargs, pattern):
    from pipeclamp.drive import simulate_valve

    with pytest.raises(InputError, match=pattern):
        simulate_valve(design.hand("master"), 1.0, **kwargs)


@pytest.fixture(scope="module")
def small_plan(design):
    from pipeclamp.study.sweep import plan

    return plan(design, "master", ["l1=0.11:0.13:3"])


@pytest.mark.parametrize("kwargs, pattern", [
    (dict(workers=0), r"^workers: must be an integer from 1 to 256, got 0"),
    (dict(workers=-1), r"^workers: "),
    (dict(workers=True), r"^workers: "),
    (dict(workers=2.5), r"^workers: "),
    (dict(chunk=-5), r"^chunk: must be an integer from 1 to 1000000 designs for 3 designs"),
    (dict(chunk=0), r"^chunk: "),
    (dict(chunk="10"), r"^chunk: "),
    (dict(scheduler="inproc://x"), r"^scheduler: the scheme 'inproc://' is not taken"),
    (dict(scheduler="tcp://:8786"), r"^scheduler: 'tcp://:8786' has no host"),
    (dict(scheduler=8786), r"^scheduler: expected tcp://HOST:PORT"),
])
def test_sweep_refuses_its_run_options(small_plan, kwargs, pattern):
    from pipeclamp.study.sweep import sweep

    with pytest.raises(InputError, match=pattern):
        sweep(small_plan, **kwargs)


@pytest.mark.parametrize("starts", [0, -1, 101, True, 2.5, "5"])
def test_synthesize_refuses_starts_out_of_range(small_plan, starts):
    from pipeclamp.study.synthesize import synthesize

    with pytest.raises(InputError, match=r"^starts: must be an integer from 1 to 100"):
        synthesize(small_plan, "swing", starts=starts)


def test_scheduler_addresses_that_are_taken(tmp_path):
    from pipeclamp.study.address import scheduler_address

    assert scheduler_address("tcp://127.0.0.1:8786") == {"address": "tcp://127.0.0.1:8786"}
    assert scheduler_address("tcp://[::1]:8786") == {"address": "tcp://[::1]:8786"}
    assert scheduler_address("scheduler.example.com:8786") == {"address": "tcp://scheduler.example.com:8786"}
    f = tmp_path / "scheduler.json"
    f.write_text(json.dumps({"address": "tcp://127.0.0.1:8786"}))
    assert scheduler_address(str(f)) == {"scheduler_file": str(f)}
    for bad in ("tcp://h:0", "tcp://h:65536", "tcp://h:8786/x", "tcp://user@h:8786", "tcp://h", "tcp://a b:1",
                "tcp://h:1\x1b", "", str(tmp_path)):
        with pytest.raises(InputError, match=r"^scheduler: "):
            scheduler_address(bad)


def test_optimize_takes_limits_as_a_dict_of_known_names(design):
    from pipeclamp.optimize.limits import resolve_limits

    h = design.hand("master")
    lim = resolve_limits(h, {"force_max": 5e4, "accel_max": 2.0}, {})
    assert lim.force_max == 5e4 and lim.accel_max == 2.0
    assert lim.speed_max == resolve_limits(h, None, {}).speed_max  # the rest are the defaults
    for bad, pattern in (({"force_mx": 1.0}, r"^limits: unknown limit 'force_mx'"),
                         ({"force_max": "a"}, r"^force_max: must be a number"),
                         ({"force_max": -1.0}, r"^force_max: must be a finite number > 0 N"),
                         ([1.0], r"^limits: expected a Limits or a dict")):
        with pytest.raises(InputError, match=pattern):
            h.optimize("time", limits=bad)
    with pytest.raises(InputError, match=r"^limits: force_max is given twice"):
        h.optimize("time", limits={"force_max": 5e4}, force_max=4e4)


def test_hand_from_json_refuses_malformed_text_naming_the_field(design):
    from pipeclamp.design.parse import hand_from_json

    h = design.hand("master")
    assert hand_from_json(h.to_json()).digest == h.digest
    d = json.loads(h.to_json())
    no_l1 = {**d, "hand": {k: v for k, v in d["hand"].items() if k != "l1"}}
    cases = [
        ("", r"not valid JSON"), ("{", r"not valid JSON"), ("[1]", r"expected an object"),
        ("{}", r"missing field 'name'"), (json.dumps({"name": "x"}), r"missing field 'hand'"),
        (json.dumps({**d, "hand": []}), r"field 'hand' must be an object"),
        (json.dumps({**d, "name": 3}), r"field 'name' must be text"),
        (json.dumps({**d, "hand": {**d["hand"], "loop": 3}}), r"field 'hand\.loop' must be the loop type's name"),
        (json.dumps(no_l1), r"hands\.master: missing field 'l1'"),
        (b"\xff", r"not valid UTF-8"), (5, r"expected the text Hand\.to_json writes"), ("[" * 100000, r"nested too deeply|not valid JSON"),
    ]
    for text, pattern in cases:
        with pytest.raises(InputError, match=r"^hand JSON: .*" + pattern):
            hand_from_json(text)


def test_results_write_checks_columns_and_metadata_before_writing(tmp_path):
    from pipeclamp.study.results import read, write

    ok = {"row": np.arange(3), "x_m": np.array([1.0, np.nan, 3.0]), "ok": np.array([True, False, True]),
          "notes": np.array(["a", "", "c"], dtype=object)}
    for name in ("r.csv", "r.parquet"):
        write(ok, tmp_path / name, {"kind": "test"})
        assert read(tmp_path / name) is not None
    bad = [
        ({}, {}, r"^columns: expected a dict of column names to arrays, got dict \(empty\)"),
        ([1], {}, r"^columns: expected a dict"),
        ({"a": np.zeros((2, 2))}, {}, r"^columns: column 'a' must be one-dimensional"),
        ({"a": [1, 2], "b": [1]}, {}, r"^columns: column 'b' has 1 values, the first column 2"),
        ({"a": np.array([1j])}, {}, r"^columns: column 'a' holds complex128 values"),
        ({"a": np.array(["2020-01-01"], dtype="datetime64[D]")}, {}, r"^columns: column 'a' holds datetime64"),
        ({1: [1]}, {}, r"^columns: a column's name must be printable text"),
        ({"a\nb": [1]}, {}, r"^columns: a column's name must be printable text"),
        ({"a": np.array([None], dtype=object)}, {}, r"^columns: column 'a' holds values that are not numbers"),
        ({"a": [1]}, {"x": float("nan")}, r"^metadata: cannot be written as JSON"),
        ({"a": [1]}, {"x": object()}, r"^metadata: cannot be written as JSON"),
        ({"a": [1]}, [], r"^metadata: expected a dict"),
    ]
    before = sorted(os.listdir(tmp_path))
    for columns, meta, pattern in bad:
        for name in ("b.csv", "b.parquet"):
            with pytest.raises(InputError, match=pattern):
                write(columns, tmp_path / name, meta)
    assert sorted(os.listdir(tmp_path)) == before
