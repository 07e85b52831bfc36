"""``pipeclamp simulate``: a work cycle through a dynamic model, forward dynamics under a force, or the
hydraulic drive under a valve command or a position controller (``--drive valve``)."""

from __future__ import annotations

import math
import sys
from pathlib import Path

from ..errors import InputError
from ..progress import working
from .common import (
    EXIT_INFEASIBLE, EXIT_OK, MOMENT_HELP, check_figure, check_rules, design_arg, figure_arg, load_design, pipe_arg,
    print_json,
)

_FORCE, _VALVE = "--drive force", "--drive valve"


def _ramped(a) -> bool:
    if a.drive == "profile":
        return (a.profile or "").startswith("table1-smooth")
    return a.drive == "valve" and (a.track or "").startswith("table1-smooth")


#: Options that only some combinations use: (option, when it applies, what it needs).
RULES = (
    ("force", lambda a: a.drive == "force", _FORCE),
    ("force_csv", lambda a: a.drive == "force", _FORCE),
    ("valve", lambda a: a.drive == "valve", _VALVE),
    ("valve_csv", lambda a: a.drive == "valve", _VALVE),
    ("track", lambda a: a.drive == "valve", _VALVE),
    ("duration", lambda a: a.drive in ("force", "valve"), "--drive force or --drive valve (a profile sets its own duration)"),
    ("no_friction", lambda a: a.model == "multibody", "--model multibody"),
    ("profile", lambda a: a.drive == "profile", "--drive profile (with --drive valve, --track PROFILE follows a profile)"),
    ("ramp", _ramped, "a table1-smooth or table1-smooth5 profile (--profile, or --track with --drive valve)"),
    ("end_arm_speed", lambda a: a.pipe is not None and a.drive == "profile",
     "--pipe SIZE and a profile (the arm's speed where the claws touch the pipe)"),
    ("pipe", lambda a: not (a.drive == "valve" and (a.track is not None or a.model != "equivalent")),
     "a profile, --drive force, or --drive valve with --valve/--valve-csv on the equivalent model"),
)

NAME = "simulate"
#: What the command does (its line in ``pipeclamp --help``).
HELP = ('a work cycle: a motion profile through a dynamic model, forward dynamics under a force, or the '
        'hydraulic drive under a valve command or a position controller')


def add_parser(sub) -> None:
    m = sub.add_parser(NAME, help=HELP)
    m.add_argument("hand", nargs="?", help="hand name (or --all)")
    m.add_argument("--all", action="store_true", help="the three hands on one time axis in the paper's order: adjusting, positioning, master")
    m.add_argument("--profile", choices=("table1", "table1-smooth", "table1-smooth5"),
                   help="the paper's Table 1 motion as published (default), or with STEP (cubic) / STEP5 ramps")
    m.add_argument("--ramp", type=float, metavar="S",
                   help="duration of each speed ramp of a table1-smooth profile, s (default 0.05)")
    m.add_argument("--model", choices=("equivalent", "multibody"), default="equivalent", help="dynamic model")
    m.add_argument("--no-friction", action="store_true", help="multibody model without joint friction")
    m.add_argument("--tilt-deg", type=float, default=0.0, metavar="DEG",
                   help="deck heel, deg, within (-45, 45): the links' weight in the hands' plane (gravity along the loop "
                        "frame's -x, docs/gravity.md) in the force or the motion and in the energy balance, in every drive "
                        "and model, with or without --pipe (default 0: level)")
    m.add_argument("--dt", type=float, default=1e-3, metavar="S",
                   help="time step, s (default 0.001); with --drive valve the output grid and the control period")
    m.add_argument("--moment", type=float, default=0.0, metavar="NM", help=MOMENT_HELP)
    pipe_arg(m, "a profile's move ends where the claws touch it (the arm speed there is reported); under --drive "
                "force the claws then press on it through a stiff, damped contact")
    m.add_argument("--end-arm-speed", type=float, metavar="RAD_S",
                   help="with --pipe and a profile: the arm must reach the pipe at most this fast, rad/s (exit status 3 "
                        "if not)")
    m.add_argument("--drive", choices=("profile", "force", "valve"), default="profile",
                   help="follow a profile (inverse dynamics, default), integrate under a given force, or run the "
                        "hydraulic drive (valve, oil, cylinder) under a valve command or a position controller")
    m.add_argument("--force", type=float, metavar="N", help="with --drive force: constant cylinder force, N")
    m.add_argument("--force-csv", metavar="FILE", help="with --drive force: force time series, CSV columns t (s), force (N)")
    m.add_argument("--valve", type=float, metavar="U",
                   help="with --drive valve: constant valve command in [-1, 1] (1: fully open, extending)")
    m.add_argument("--valve-csv", metavar="FILE",
                   help="with --drive valve: valve command time series, CSV columns t (s), u (1, in [-1, 1])")
    m.add_argument("--track", metavar="PROFILE",
                   help="with --drive valve: follow a profile with the position controller and report the tracking "
                        "error: table1, table1-smooth, table1-smooth5, optimal (the minimum-time move), or a .csv "
                        "(t, s[, sdot, sddot]) or .json (`pipeclamp optimize --json`) file")
    m.add_argument("--duration", type=float, metavar="S",
                   help="with --drive force or --drive valve: how long to integrate, s (valve default: until well past "
                        "the stroke end at the command's speed, or the command table's length)")
    m.add_argument("--csv", metavar="FILE", help="write every time step to a CSV file (units in the header)")
    figure_arg(m, "the figures after the paper's (one quantity per panel)")
    from .draw import animation_args

    animation_args(m, "the mechanism moving through the run, the force (and pressure) beside the time stamp")
    m.add_argument("--json", action="store_true", help="print the arrays and the summary as one JSON object")
    design_arg(m)


def _check_combination(args) -> None:
    """What the options given must make together (the single options: :data:`RULES`)."""
    given = args.given
    if args.drive == "valve":
        if args.all:
            raise InputError("--drive valve: give one HAND, not --all")
        if sum(k in given for k in ("valve", "valve_csv", "track")) != 1:
            raise InputError("--drive valve: give one of --valve U, --valve-csv FILE or --track PROFILE")
        if "track" in given and "duration" in given:
            raise InputError("--duration: with --track the run lasts the profile's duration")
        if args.model != "equivalent" and "track" in given:
            raise InputError("--track: the position controller drives the equivalent model (omit --model)")


def run(args) -> int:
    from ..simulate import make_profile, simulate, simulate_cycle, simulate_forward, write_csv
    from .output import kN, simulate_json, simulate_summary, wrote

    check_rules(args, RULES)
    check_figure(args)
    from .draw import check_animation_options

    check_animation_options(args)
    if args.csv is not None:
        from ..outdir import check_file

        check_file(args.csv, "--csv")
    design = load_design(args.design)
    friction = not args.no_friction
    if args.all == bool(args.hand):
        raise InputError("simulate: give one HAND or --all")
    _check_combination(args)
    profile = args.profile or "table1"
    ramp = 0.05 if args.ramp is None else args.ramp
    if args.drive == "valve":
        return _run_valve(args, design.hand(args.hand), ramp)
    if args.end_arm_speed is not None and (not math.isfinite(args.end_arm_speed) or args.end_arm_speed < 0):
        raise InputError(f"--end-arm-speed: must be a finite number >= 0 rad/s, got {args.end_arm_speed!r}")
    if args.drive == "force":
        if args.all:
            raise InputError("--drive force: give one HAND, not --all")
        if (args.force is None) == (args.force_csv is None):
            raise InputError("--drive force: give --force N or --force-csv FILE")
        if args.duration is None:
            raise InputError("--drive force: give --duration S (s)")
        if args.model != "equivalent":
            raise InputError("--drive force: forward dynamics uses the equivalent model")
        if args.force_csv is not None:
            from ..forward import read_force_csv

            force = read_force_csv(args.force_csv)
        else:
            force = args.force
        with working(f"forward run of hand '{args.hand}'"):
            runs = [simulate_forward(design.hand(args.hand), force, args.duration, args.moment, args.dt,
                                     pipe=args.pipe, tilt_deg=args.tilt_deg)]
    elif args.all:
        with working("simulating the cycle"):
            runs = simulate_cycle(design, profile, args.model, friction, args.dt, ramp, args.moment, args.pipe,
                                  args.end_arm_speed, tilt_deg=args.tilt_deg)
    else:
        h = design.hand(args.hand)
        with working(f"simulating hand '{h.name}'"):
            runs = [simulate(h, make_profile(h, profile, args.dt, ramp), args.model, friction, args.moment,
                             pipe=args.pipe, end_arm_speed=args.end_arm_speed, tilt_deg=args.tilt_deg)]
    too_fast = [r for r in runs if r.contact and r.contact.get("within_end_arm_speed") is False]
    if args.csv is not None:
        write_csv(runs, args.csv)
        wrote(args.csv, args)
    if args.plot is not None:
        from ..plots import plot_runs

        plot_runs(runs, args.plot, dpi=args.dpi)
        wrote(args.plot, args)
    if args.animate is not None:
        from .draw import animate_runs

        animate_runs(args, design, runs)
    if args.json:
        if len(runs) == 1:
            print_json(simulate_json(runs[0].as_dict()))
        else:
            cols: dict = {"hand": []}
            for r in runs:
                cols["hand"] += [r.hand.name] * len(r.t)
                for k, v in r.as_dict(summary=False).items():
                    if isinstance(v, dict):
                        for joint, arr in v.items():
                            cols.setdefault(k, {}).setdefault(joint, []).extend(arr)
                    else:
                        cols.setdefault(k, []).extend(v)
            cols["summary"] = {"hands": [simulate_summary(r.summary()) for r in runs], "cycle_time_s": float(runs[-1].t[-1])}
            print_json(cols)
        return _too_fast(too_fast)
    for r in runs:
        sm = simulate_summary(r.summary())
        print(f"{r.hand.name}: {sm['source']}, {r.model} model, {sm['duration_s']:.4g} s from t = {r.t[0]:.4g} s")
        back = "" if sm["returns_to_start"] is None else "; returns to start: " + (
            "yes" if sm["returns_to_start"] else "no (%+.3f mm)" % (sm["end_offset_m"] * 1e3))
        print(f"  stroke reached {sm['stroke_reached_m'] * 1e3:.3f} of {sm['stroke_length_m'] * 1e3:.3f} mm{back} "
              f"(speed limited by {sm['speed_limited_by']})")
        print(f"  peak |force| {kN(sm['peak_force_N'])} at t = {sm['peak_force_time_s']:.4g} s")
        if "peak_reactions_N" in sm:
            print("  peak reactions per claw: " + ", ".join(f"{k} {kN(v)}" for k, v in sm["peak_reactions_N"].items()))
        _print_energy(sm["energy"])
        if "end" in sm:
            print(f"  stopped: {sm['end']} at t = {sm['end_time_s']:.6g} s")
        if "contact" in sm:
            _print_contact(sm["contact"])
        for n in sm["notes"]:
            print(f"  note: {n}")
    return _too_fast(too_fast)


def _print_contact(c) -> None:
    from .output import kN

    if c["t_contact_s"] is None:
        print(f"  pipe {c['pipe']}: {c.get('note', 'not reached')}")
        return
    print(f"  pipe {c['pipe']}: contact at s = {c['s_contact_m']:.6g} m, t = {c['t_contact_s']:.6g} s; arm speed "
          f"{c['arm_speed_at_contact_rad_per_s']:.6g} rad/s, piston speed {c['piston_speed_at_contact_m_per_s']:.6g} m/s")
    if "peak_clamp_force_N" in c:
        stat = "" if c["static_clamp_force_N"] is None else f" (static clamp at the final force: {kN(c['static_clamp_force_N'])})"
        print(f"  clamping force: peak {kN(c['peak_clamp_force_N'])}, final {kN(c['final_clamp_force_N'])}{stat}")


def _print_energy(e) -> None:
    """The run's one energy account (Simulation.energy_account), in two lines whose terms add up."""
    print(f"  energy: the cylinder delivers {e['supply_work_J']:.6g} J and takes back {e['returned_work_J']:.6g} J "
          f"from the load: net work {e['cylinder_work_J']:.6g} J")
    lhs = "net work" + (f" + moment work {e['moment_work_J']:.6g} J" if e["moment_work_J"] else "") \
        + (f" + gravity work {e['gravity_work_J']:.6g} J" if "gravity_work_J" in e else "")
    if e["kinetic_energy_change_J"] is None:
        terms = [("joint friction", e["friction_loss_J"])]
        print(f"  {lhs} = kinetic energy change (not computed: the run does not start and end at rest) + "
              + " + ".join(f"{k} {v:.6g} J" for k, v in terms))
        return
    terms = [("kinetic energy change", e["kinetic_energy_change_J"]), ("contact energy", e["contact_energy_J"]),
             ("contact loss", e["contact_loss_J"]), ("joint friction", e["friction_loss_J"])]
    shown = [f"{k} {v:.6g} J" for k, v in terms if v or k == "kinetic energy change"]
    print(f"  {lhs} = " + " + ".join(shown) + f" (balance {e['balance_error_J']:.2g} J, {e['method']})")


def _too_fast(runs) -> int:
    for r in runs:
        c = r.contact
        print(f"pipeclamp: infeasible: hand '{r.hand.name}' reaches the pipe with the arm at {c['arm_speed_at_contact_rad_s']:.6g} "
              f"rad/s, above --end-arm-speed {c['end_arm_speed_rad_s']:g} rad/s", file=sys.stderr)
    return EXIT_INFEASIBLE if runs else EXIT_OK


def _run_valve(args, hand, ramp: float) -> int:
    from ..drive import simulate_valve, track
    from ..drive.control import track_profile
    from ..drive.plant import check_command
    from ..drive.run import read_command_csv

    if args.track is not None:
        with working(f"tracking {args.track} with hand '{hand.name}'"):
            run = track(hand, track_profile(hand, args.track, args.dt, ramp), args.moment, args.dt, tilt_deg=args.tilt_deg)
    else:
        csv_file = args.valve_csv
        command = read_command_csv(csv_file) if csv_file is not None else check_command(args.valve, "--valve")
        source = f"csv:{Path(csv_file).name}" if csv_file is not None else None
        with working(f"running the drive of hand '{hand.name}'"):
            run = simulate_valve(hand, command, args.duration, args.moment, args.dt, model=args.model,
                                 source=source, friction=not args.no_friction, pipe=args.pipe, tilt_deg=args.tilt_deg)
    from .output import MPa, kN, simulate_json, simulate_summary, wrote

    if args.csv is not None:
        run.write_csv(args.csv)
        wrote(args.csv, args)
    if args.plot is not None:
        from ..drive.plots import plot_drive

        plot_drive(run, args.plot, dpi=args.dpi)
        wrote(args.plot, args)
    if args.animate is not None:
        from .draw import animate_runs

        animate_runs(args, load_design(args.design), [run])
    if args.json:
        print_json(simulate_json(run.as_dict()))
        return 0
    sm = simulate_summary(run.summary())
    print(f"{run.hand.name}: {sm['source']}, hydraulic drive, {sm['model']} model, {sm['duration_s']:.4g} s")
    print(f"  stroke reached {sm['stroke_reached_m'] * 1e3:.3f} of {sm['stroke_length_m'] * 1e3:.3f} mm"
          + (f", the stroke end at t = {sm['time_to_reach_s']:.6g} s" if sm["reached_end"]
             else f" at t = {sm['time_to_reach_s']:.6g} s"))
    print(f"  peak pressures: bore {MPa(sm['peak_pressure_bore_Pa'])}, annulus "
          f"{MPa(sm['peak_pressure_annulus_Pa'])}; peak speed {sm['peak_speed_m_per_s']:.4g} m/s "
          f"(limited by {sm['speed_limited_by']}); peak |force| {kN(sm['peak_force_N'])}")
    print(f"  energy from the supply {sm['supply_energy_J']:.6g} J: mechanical work {sm['mechanical_work_J']:.6g} J, "
          f"throttling loss {sm['throttling_loss_J']:.6g} J, compression {sm['compression_energy_J']:.6g} J")
    print(f"  lowest hydraulic natural frequency {sm['lowest_natural_frequency_Hz']:.4g} Hz")
    if "contact" in sm:
        c = sm["contact"]
        if c["t_contact_s"] is None:
            print(f"  pipe {c['pipe']}: not reached (contact at s = {c['s_contact_m']:.6g} m)")
        else:
            print(f"  pipe {c['pipe']}: contact at s = {c['s_contact_m']:.6g} m, t = {c['t_contact_s']:.6g} s; arm speed "
                  f"{c['arm_speed_at_contact_rad_per_s']:.6g} rad/s; clamping force at the end {kN(c['final_clamp_force_N'])} "
                  f"(bore at {MPa(c['pressure_bore_final_Pa'])}), peak {kN(c['peak_clamp_force_N'])}")
    if "tracking_error_max_m" in sm:
        print(f"  tracking error: max {sm['tracking_error_max_m'] * 1e3:.4g} mm at t = "
              f"{sm['tracking_error_max_time_s']:.4g} s, rms {sm['tracking_error_rms_m'] * 1e3:.4g} mm, at the end "
              f"{sm['tracking_error_end_m'] * 1e3:.4g} mm")
    for n in sm["notes"]:
        print(f"  note: {n}")
    return 0
