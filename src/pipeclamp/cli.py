"""The ``pipeclamp`` command line.

Commands:

* ``pipeclamp hands``: the hands of a design, their loops, strokes and swings;
* ``pipeclamp eval HAND --s S ...``: kinematics and cylinder force at one point;
* ``pipeclamp equations``: the paper's equations checked (the generated report);
* ``pipeclamp codegen --out DIR [--build]``: the C library of a design;
* ``pipeclamp derive``: regenerate the generated tree (runs the SymPy derivation
  in a separate process; this runtime never imports SymPy).

Errors in the input print one line on standard error and exit with status 2.
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys

import numpy as np

from .design import load_design
from .errors import PipeclampError
from .state import FIELDS, STATE_FIELDS


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2, no usage dump
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _design_arg(p):
    p.add_argument("--design", metavar="FILE", help="design file (TOML); default: the embedded reference design")


def build_parser() -> argparse.ArgumentParser:
    ap = _Parser(prog="pipeclamp", description="Kinematics and dynamics of the clamping manipulator of a drill-pipe racking robot.")
    ap.add_argument("--version", action="version", version=f"pipeclamp {_version()}")
    sub = ap.add_subparsers(dest="command", required=True, parser_class=_Parser)

    h = sub.add_parser("hands", help="list the hands of a design: loop, stroke (m), start angles (deg), swing (deg)")
    _design_arg(h)
    h.add_argument("--json", action="store_true", help="print one JSON object")

    e = sub.add_parser("eval", help="kinematics and cylinder force of one hand at one piston state")
    e.add_argument("hand", help="hand name: master, positioning, adjusting, or another hand of the design")
    e.add_argument("--s", type=float, required=True, metavar="S", help="piston-rod coordinate s, m (within the hand's stroke)")
    e.add_argument("--sdot", type=float, default=0.0, metavar="V", help="piston-rod speed ds/dt, m/s (default 0)")
    e.add_argument("--sddot", type=float, default=0.0, metavar="A", help="piston-rod acceleration, m/s^2 (default 0)")
    e.add_argument(
        "--moment", type=float, default=0.0, metavar="M",
        help="resisting moment on each arm, N*m: generalized force -M on phi1, as in Eq. 9 (default 0)",
    )
    e.add_argument("--model", choices=("equivalent", "multibody"), default="equivalent",
                   help="dynamic model: the paper's equivalent model (default) or the multibody model with joint "
                        "reactions (N, per claw) and friction power (W)")
    e.add_argument("--no-friction", action="store_true", help="multibody model without joint friction")
    _design_arg(e)
    e.add_argument("--json", action="store_true", help="print one JSON object (SI units, angles in rad)")

    m = sub.add_parser("simulate", help="a work cycle: a motion profile through a dynamic model, or forward dynamics under a force")
    m.add_argument("hand", nargs="?", help="hand name (or --all)")
    m.add_argument("--all", action="store_true", help="the three hands on one time axis: positioning, adjusting, master")
    m.add_argument("--profile", default="table1", choices=("table1", "table1-smooth", "table1-smooth5"),
                   help="the paper's Table 1 motion as published (default), or with STEP (cubic) / STEP5 ramps")
    m.add_argument("--ramp", type=float, default=0.05, metavar="S", help="duration of each speed ramp, s (default 0.05)")
    m.add_argument("--model", choices=("equivalent", "multibody"), default="equivalent", help="dynamic model")
    m.add_argument("--no-friction", action="store_true", help="multibody model without joint friction")
    m.add_argument("--dt", type=float, default=1e-3, metavar="S", help="time step, s (default 0.001)")
    m.add_argument("--moment", type=float, default=0.0, metavar="NM", help="resisting moment on each arm, N*m")
    m.add_argument("--drive", choices=("profile", "force"), default="profile",
                   help="follow a profile (inverse dynamics, default) or integrate under a given force")
    m.add_argument("--force", type=float, metavar="N", help="with --drive force: constant cylinder force, N")
    m.add_argument("--force-csv", metavar="FILE", help="with --drive force: force time series, CSV columns t (s), force (N)")
    m.add_argument("--duration", type=float, metavar="S", help="with --drive force: how long to integrate, s")
    m.add_argument("--csv", metavar="FILE", help="write every time step to a CSV file (units in the header)")
    m.add_argument("--plot", metavar="FILE.png", help="write the figures after the paper's to a PNG file")
    m.add_argument("--json", action="store_true", help="print the arrays and the summary as one JSON object")
    _design_arg(m)

    o = sub.add_parser("optimize", help="an optimal piston move of one hand under force, flow and motion limits")
    o.add_argument("hand", nargs="?", help="hand name (or --sequence)")
    o.add_argument("--sequence", action="store_true",
                   help="the clamping sequence: positioning, adjusting, master, each closing in its minimum time")
    o.add_argument("--overlap", type=float, default=0.0, metavar="S",
                   help="with --sequence: how long each hand may start before the one before finishes, s (default 0)")
    o.add_argument("--model", choices=("equivalent", "multibody"), default="equivalent",
                   help="dynamic model of the force limits (multibody: with joint friction)")
    o.add_argument("--no-friction", action="store_true", help="multibody model without joint friction")
    o.add_argument("--objective", choices=("time", "energy", "jerk", "mix"), default="time",
                   help="what to minimize: time (the move's duration), energy (the hydraulic energy, integral of "
                        "F*sdot where positive, J), jerk (integral of jerk^2, m^2/s^5), or mix (--weights); energy and "
                        "jerk need --duration")
    o.add_argument("--weights", metavar="TERM=W,...",
                   help="with --objective mix: weights of the terms time, energy, jerk, each scaled by its size on the "
                        "minimum-time move, e.g. time=1,jerk=0.01")
    o.add_argument("--duration", type=float, metavar="S", help="duration of the move for energy and jerk, s")
    o.add_argument("--jerk-max", type=float, metavar="M_S3", help="jerk limit, m/s^3 (default: none)")
    o.add_argument("--from", dest="s_from", type=float, metavar="S0", help="start, m (default: the stroke start)")
    o.add_argument("--to", dest="s_to", type=float, metavar="S1", help="end, m (default: the stroke end)")
    o.add_argument("--force-max", type=float, metavar="N", help="extending force limit, N (default: supply pressure x bore area)")
    o.add_argument("--force-min", type=float, metavar="N",
                   help="retracting force limit, N, negative (default: -supply pressure x annulus area)")
    o.add_argument("--speed-max", type=float, metavar="M_S", help="extending speed limit, m/s (default: pump flow / bore area)")
    o.add_argument("--speed-min", type=float, metavar="M_S",
                   help="retracting speed limit, m/s, negative (default: -pump flow / annulus area)")
    o.add_argument("--accel-max", type=float, metavar="M_S2", help="acceleration limit, m/s^2 (default: none)")
    o.add_argument("--moment", type=float, default=0.0, metavar="NM", help="resisting moment on each arm, N*m")
    o.add_argument("--end-arm-speed", type=float, metavar="RAD_S",
                   help="end the move with the arm turning at most this fast, rad/s (a gentle contact), instead of at rest")
    o.add_argument("--intervals", type=int, default=100, metavar="N", help="intervals over the stroke (default 100)")
    o.add_argument("--json", action="store_true", help="print the result as one JSON object")
    o.add_argument("--plot", metavar="FILE.png", help="write the move's figures (simulated on a 10x finer grid)")
    _design_arg(o)

    q = sub.add_parser("equations", help="the paper's equations checked against the derivation")
    q.add_argument("--json", action="store_true", help="print the whole report as JSON")
    _design_arg(q)

    c = sub.add_parser("codegen", help="write the C library of a design: sources, header, Makefile, CMakeLists.txt, example")
    _design_arg(c)
    c.add_argument("--out", metavar="DIR", required=True, help="output folder")
    c.add_argument("--build", action="store_true",
                   help="also compile it (libpipeclamp.a, libpipeclamp.so, example; $CC, -std=c99 -Wall -Wextra -Werror -O2) "
                        "and check it against the CasADi functions (relative difference at most 1e-12)")

    d = sub.add_parser("derive", help="regenerate CasADi functions and reports from a design (needs SymPy)")
    _design_arg(d)
    d.add_argument("--out", metavar="DIR", default="generated", help="output folder (default: ./generated)")
    return ap


def _version() -> str:
    from . import __version__

    return __version__


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        commands = {"hands": cmd_hands, "eval": cmd_eval, "simulate": cmd_simulate, "optimize": cmd_optimize,
                    "equations": cmd_equations, "codegen": cmd_codegen, "derive": cmd_derive}
        return commands[args.command](args)
    except PipeclampError as exc:
        print(f"pipeclamp: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        return 0


# --------------------------------------------------------------------------------------
def cmd_hands(args) -> int:
    design = load_design(args.design)
    rows = []
    for h in design:
        sol = h.solve_loop(np.array(h.stroke))
        r = h.solve_loop(np.linspace(*h.stroke, 201)).dp1_ds
        rows.append({
            "hand": h.name,
            "loop": h.loop.name,
            "stroke_m": list(h.stroke),
            "phi1_deg": [math.degrees(float(x)) for x in sol.p1],
            "phi2_deg": [math.degrees(float(x)) for x in sol.p2],
            "swing_deg": abs(math.degrees(float(sol.p1[1] - sol.p1[0]))),
            "dphi1_ds_rad_per_m": [float(r.min()), float(r.max())],
            "branch": h.branch,
        })
    if args.json:
        print(json.dumps({"design": design.source, "hands": rows}, indent=2))
        return 0
    print(f"design: {design.source}")
    print(f"{'hand':<12} {'loop':<6} {'stroke (m)':<18} {'phi1 (deg)':<18} {'swing (deg)':>11}  {'dphi1/ds (rad/m)':<18}")
    for r in rows:
        print(
            f"{r['hand']:<12} {r['loop']:<6} {r['stroke_m'][0]:.4f} .. {r['stroke_m'][1]:<8.4f} "
            f"{r['phi1_deg'][0]:7.3f} .. {r['phi1_deg'][1]:<7.3f} {r['swing_deg']:11.3f}  "
            f"{r['dphi1_ds_rad_per_m'][0]:.3f} .. {r['dphi1_ds_rad_per_m'][1]:.3f}"
        )
    return 0


def cmd_eval(args) -> int:
    from .model import check_inputs

    design = load_design(args.design)
    hand = design.hand(args.hand)
    check_inputs(hand, args.s, args.sdot, args.sddot, args.moment)  # before any code is compiled or derived
    st = hand.state(args.s, sdot=args.sdot, sddot=args.sddot, moment=args.moment, model=args.model,
                    friction=not args.no_friction)
    out = st.as_dict()
    if args.json:
        print(json.dumps(out))
        return 0
    print(f"hand {hand.name} (loop {hand.loop.name}), design {design.source}")
    for name, unit in STATE_FIELDS.items():
        v = out[name]
        extra = f"  ({math.degrees(v):.4f} deg)" if unit == "rad" else ""
        print(f"  {name:<12} {v:>16.9g} {unit:<8} {FIELDS[name][1]}{extra}")
    if "reactions" in out:
        print(f"  reactions per claw, N ({'with' if not args.no_friction else 'without'} joint friction):")
        for k, v in out["reactions"].items():
            print(f"    {k:<12} {v:>14.9g} N")
        print(f"  {'friction_power':<12} {out['friction_power']:>16.9g} W        power of the joint friction, whole hand")
    return 0


def cmd_simulate(args) -> int:
    from .errors import InputError
    from .simulate import make_profile, simulate, simulate_cycle, simulate_forward, write_csv

    design = load_design(args.design)
    friction = not args.no_friction
    if args.all == bool(args.hand):
        raise InputError("simulate: give one HAND or --all")
    if args.drive == "force":
        if args.all:
            raise InputError("--drive force: give one HAND, not --all")
        if (args.force is None) == (args.force_csv is None):
            raise InputError("--drive force: give --force N or --force-csv FILE")
        if args.duration is None:
            raise InputError("--drive force: give --duration S (s)")
        if args.model != "equivalent":
            raise InputError("--drive force: forward dynamics uses the equivalent model")
        if args.force_csv:
            from .forward import read_force_csv

            force = read_force_csv(args.force_csv)
        else:
            force = args.force
        runs = [simulate_forward(design.hand(args.hand), force, args.duration, args.moment, args.dt)]
    elif args.all:
        runs = simulate_cycle(design, args.profile, args.model, friction, args.dt, args.ramp, args.moment)
    else:
        h = design.hand(args.hand)
        runs = [simulate(h, make_profile(h, args.profile, args.dt, args.ramp), args.model, friction, args.moment)]
    if args.csv:
        write_csv(runs, args.csv)
    if args.plot:
        from .plots import plot_runs

        plot_runs(runs, args.plot)
    if args.json:
        if len(runs) == 1:
            print(json.dumps(runs[0].as_dict()))
        else:
            cols: dict = {"hand": []}
            for r in runs:
                cols["hand"] += [r.hand] * len(r.t)
                for k, v in r.as_dict(summary=False).items():
                    if isinstance(v, dict):
                        for joint, arr in v.items():
                            cols.setdefault(k, {}).setdefault(joint, []).extend(arr)
                    else:
                        cols.setdefault(k, []).extend(v)
            cols["summary"] = {"hands": [r.summary() for r in runs], "cycle_time_s": float(runs[-1].t[-1])}
            print(json.dumps(cols))
        return 0
    for r in runs:
        sm = r.summary()
        print(f"{r.hand}: {sm['source']}, {r.model} model, {sm['duration_s']:.4g} s from t = {r.t[0]:.4g} s")
        print(f"  stroke reached {sm['stroke_reached_m'] * 1e3:.3f} of {sm['stroke_length_m'] * 1e3:.3f} mm; "
              f"returns to start: {'yes' if sm['returns_to_start'] else 'no (%+.3f mm)' % (sm['end_offset_m'] * 1e3)}")
        print(f"  peak |force| {sm['peak_force_N']:.4g} N at t = {sm['peak_force_time_s']:.4g} s; "
              f"energy used {sm['energy_used_J']:.4g} J")
        if "peak_reactions_N" in sm:
            print("  peak reactions per claw: " + ", ".join(f"{k} {v:.4g} N" for k, v in sm["peak_reactions_N"].items())
                  + f"; friction loss {sm['friction_loss_J']:.4g} J")
        if "end" in sm:
            print(f"  stopped: {sm['end']} at t = {sm['end_time_s']:.6g} s")
        for n in sm["notes"]:
            print(f"  note: {n}")
    return 0


def cmd_optimize(args) -> int:
    from .errors import InputError

    design = load_design(args.design)
    overrides = {k: getattr(args, k) for k in ("force_max", "force_min", "speed_max", "speed_min", "accel_max")}
    overrides = {k: v for k, v in overrides.items() if v is not None}
    if args.sequence == bool(args.hand):
        raise InputError("optimize: give one HAND or --sequence")
    if args.sequence:
        from .optimize import sequence

        if args.objective != "time":
            raise InputError("--sequence: minimizes the cycle time (--objective time)")
        seq = sequence(design, args.overlap, moment=args.moment, intervals=args.intervals, **overrides)
        if args.json:
            print(json.dumps(seq.as_dict()))
        elif seq.status == "infeasible":
            print(f"pipeclamp: infeasible: {seq.message}", file=sys.stderr)
        else:
            for m, st in zip(seq.moves, seq.starts):
                print(f"{m.hand:<12} starts {st:9.4f} s, closes in {m.duration:.6g} s ({m.status})")
            print(f"cycle time {seq.cycle_time:.6g} s (overlap {seq.overlap:g} s)")
        return {"optimal": 0, "infeasible": 3}.get(seq.status, 4)
    hand = design.hand(args.hand)
    extra = {"duration": args.duration, "jerk_max": args.jerk_max} if args.objective != "time" or args.jerk_max else {}
    if args.objective == "mix":
        extra["weights"] = _parse_weights(args.weights)
    if args.model != "equivalent":
        extra.update(model=args.model, friction=not args.no_friction, duration=args.duration, jerk_max=args.jerk_max)
    res = hand.optimize(args.objective, s_from=args.s_from, s_to=args.s_to, moment=args.moment, intervals=args.intervals,
                        end_arm_speed=args.end_arm_speed, **extra, **overrides)
    if args.plot and res.status != "infeasible":
        from .plots import plot_runs

        plot_runs([res.simulate()], args.plot)
    if args.json:
        print(json.dumps(res.as_dict()))
    elif res.status == "infeasible":
        print(f"pipeclamp: infeasible: {res.message}", file=sys.stderr)
    else:
        unit = {"time": "s", "energy": "J", "jerk": "m^2/s^5", "mix": "(scaled)"}[res.objective]
        print(f"{hand.name}: {res.objective}-optimal move {res.s[0]:.6g} -> {res.s[-1]:.6g} m: {res.status}, "
              f"{res.duration:.6g} s, objective {res.objective_value:.6g} {unit} (solved in {res.solve_time * 1e3:.1f} ms)")
        print(f"  peak force {np.max(np.abs(res.force)):.6g} N, peak speed {np.max(np.abs(res.sdot)):.6g} m/s")
        print("  largest relative violation on a 10x finer grid: "
              + ", ".join(f"{k} {v:.1e}" for k, v in res.violation.items()))
        if res.status != "optimal":
            print(f"  {res.message}")
    return {"optimal": 0, "infeasible": 3}.get(res.status, 4)


def _parse_weights(text):
    from .errors import InputError

    if not text:
        raise InputError("--weights: the mix objective needs weights, e.g. time=1,jerk=0.01")
    out = {}
    for part in text.split(","):
        key, _, val = part.partition("=")
        try:
            out[key.strip()] = float(val)
        except ValueError:
            raise InputError(f"--weights: expected TERM=NUMBER, got {part!r}") from None
    return out


def cmd_equations(args) -> int:
    from importlib import resources

    report = json.loads(resources.files("pipeclamp.generated").joinpath("equations.json").read_text())
    if args.design:
        from .table1 import check_design

        design = load_design(args.design)
        report["table1"] = [c.as_dict() for c in check_design(design)]
        report["table1_design"] = design.source
    if args.json:
        print(json.dumps(report, indent=2))
        return 0
    print(f"The paper's equations, checked ({report['generator']}); full report: generated/equations.md")
    width = max(len(e["equation"]) for e in report["equations"])
    for e in report["equations"]:
        print(f"  {e['equation']:<{width}}  {e['verdict']:<31} {e['method']}")
        if e["verdict"] == "differs":
            for d in e["differences"]:
                print(f"      - {_plain(d)}")
    print("Table 1 (extend against retract stroke):")
    for t in report["table1"]:
        print(f"  {t['hand']:<12} {t['statement']}")
    return 0


def _plain(text: str) -> str:
    """Strip the LaTeX dollar signs for the terminal."""
    return text.replace("$", "")


def cmd_codegen(args) -> int:
    design = load_design(args.design)  # validate before anything is written
    cmd = [sys.executable, "-m", "pipeclamp_derive", "codegen", "--out", args.out]
    if args.design:
        cmd += ["--design", args.design]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        print(proc.stderr.strip().splitlines()[-1] if proc.stderr.strip() else "pipeclamp: error: codegen failed", file=sys.stderr)
        return proc.returncode
    print(proc.stdout, end="")
    if args.build:
        from .compiled import build_folder, check_folder

        for p in build_folder(args.out):
            print(p)
        worst = check_folder(design, args.out)
        for name, err in worst.items():
            print(f"check {name}: largest relative difference from the CasADi functions {err:.2e}")
        if max(worst.values()) > 1e-12:
            print("pipeclamp: error: the compiled library differs from the CasADi functions by more than 1e-12", file=sys.stderr)
            return 1
    return 0


def cmd_derive(args) -> int:
    cmd = [sys.executable, "-m", "pipeclamp_derive", "all", "--out", args.out]
    if args.design:
        cmd += ["--design", args.design]
    return subprocess.call(cmd)


if __name__ == "__main__":
    sys.exit(main())
