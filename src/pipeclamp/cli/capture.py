"""``pipeclamp capture``: a hanging stand caught, centred and clamped by the hands in their order."""

from __future__ import annotations

from ..errors import InputError
from .common import check_figure, design_arg, figure_arg, load_design, print_json

NAME = "capture"
#: What the command does (its line in ``pipeclamp --help``).
HELP = ("the clamping task end to end: a hanging stand, free to swing, caught, centred and clamped by the hands "
        "in their order")


def _pair(text, option):
    try:
        a, b = (float(x) for x in str(text).split(","))
    except ValueError:
        raise InputError(f"{option}: give two numbers X,Y (e.g. 0.01,-0.005), got {text!r}") from None
    return (a, b)


def add_parser(sub) -> None:
    from .. import pipes as _pipes
    from ..capture import run as R
    from .draw import animation_args

    c = sub.add_parser(NAME, help=HELP)
    c.add_argument("--pipe", default="5in", metavar="SIZE", help="the stand's pipe: a catalogue size, e.g. 5in")
    c.add_argument("--stand-length", type=float, default=_pipes.STAND_LENGTH, metavar="M",
                   help=f"the stand's length, m, {_pipes.STAND_LENGTH_RANGE[0]:g} to {_pipes.STAND_LENGTH_RANGE[1]:g} "
                        "as clamp and sea-state take it (its mass from the catalogue's mass per length)")
    c.add_argument("--offset", metavar="X,Y",
                   help="the stand's axis at the hands' mean height at the start, m, in the hands' frame (X along the "
                        "symmetry lines toward the pipe, Y across) (default 0,0: centred)")
    c.add_argument("--velocity", metavar="VX,VY", help="its velocity there at the start, m/s (default 0,0)")
    c.add_argument("--sequence", metavar="LIST",
                   help="the hands in their order, comma-separated; each starts when the one before it has stopped, or "
                        "NAME@contact, NAME@centred, NAME@stopped (that event of the hand before), NAME@T (at T s); "
                        "'none': every hand stays open (give --duration) (default: adjusting,positioning,master, the "
                        "paper's order)")
    c.add_argument("--centre-tolerance", type=float, default=R.CENTRE_TOLERANCE, metavar="M",
                   help="the pipe counts as centred within this distance of a hand's centre, m")
    c.add_argument("--duration", type=float, metavar="S",
                   help=f"how long to run, s (default: until the last hand has stopped and {R.SETTLE:g} s more; at "
                        f"most {R.MAX_DURATION:g})")
    c.add_argument("--drive", choices=("valve", "force"), default="valve",
                   help="valve: each hand's valve drive under its position controller; force: the supply pressure's "
                        "cylinder force, ramped")
    c.add_argument("--pipe-fixed", action="store_true", help="the pipe's centre fixed (as clamp and simulate have it)")
    c.add_argument("--no-friction", action="store_true", help="no friction between the claws and the pipe")
    c.add_argument("--dt", type=float, default=R.DT, metavar="S", help="output step, s; events are found to within it")
    figure_arg(c, "the centring error, contact forces, pressures and energy account against time (with --envelope: "
                  "the envelope's map)")
    c.add_argument("--envelope", action="store_true",
                   help="the capture envelope: a capture from every starting state of --offset-range and --velocity-range "
                        "(on Dask, one process per core), which are captured and the peak impact force")
    c.add_argument("--offset-range", metavar="XLO:XHI:NX,YLO:YHI:NY",
                   help="with --envelope: the starting offsets, m (a single value for an axis: X or Y fixed; a range that "
                        "starts with a minus sign is given as --offset-range=-0.01:0.01:3,0)")
    c.add_argument("--velocity-range", default="0,0", metavar="VXLO:VXHI:NX,VYLO:VYHI:NY",
                   help="with --envelope: the starting velocities, m/s")
    c.add_argument("--out", metavar="FILE", help="with --envelope: write its rows to FILE (.parquet or .csv, by its "
                                                 "extension; units in the metadata or the header)")
    c.add_argument("--scheduler", metavar="ADDRESS",
                   help="with --envelope: a dask.distributed scheduler, tcp://HOST:PORT (default: local processes)")
    c.add_argument("--csv", metavar="FILE",
                   help="write every output step to a CSV file (units in the header): t, per hand s, sdot, the "
                        "cylinder force, the valve command and pressures (valve drive), the stand's offset from the "
                        "hand's centre, each claw's normal force and gap; the energies")
    animation_args(c, "the hands and the stand moving, the contact force beside the time stamp")
    c.add_argument("--json", action="store_true",
                   help="print one JSON object (SI units, each number's key ending in its unit; schema "
                        "pipeclamp/schemas/capture.schema.json)")
    design_arg(c)


#: The units of the capture's series written by --csv (hand:name, or the name alone).
CSV_UNITS = {"s": "m", "sdot": "m/s", "force": "N", "u": "1", "p_bore": "Pa", "p_annulus": "Pa", "p_supply": "Pa",
             "q_pump": "m^3/s", "q_valves": "m^3/s", "X": "m",
             "claw_normal": "N", "contact": "m", "kinetic": "J", "potential": "J", "contact_energy": "J",
             "stand_kinetic": "J"}
#: The columns of the series with two components: the stand's offset (X, Y), each claw's normal force and gap.
_PARTS = {"X": ("offset_x", "offset_y"), "claw_normal": ("claw1_normal", "claw2_normal"),
          "contact": ("claw1_gap", "claw2_gap")}


def write_csv(result, path, option: str = "--csv") -> None:
    """The capture's series at every output step into one CSV file (units in the header), whole or untouched."""
    import csv

    import numpy as np

    from ..outdir import atomic_output

    cols = {"t (s)": np.asarray(result.t, dtype=float)}
    for key, v in result.series.items():
        name = key.rsplit(":", 1)[-1]
        if name not in CSV_UNITS:
            continue
        v = np.asarray(v, dtype=float)
        hand = key.rsplit(":", 1)[0] + "." if ":" in key else ""
        if v.ndim == 1:
            cols[f"{hand}{name} ({CSV_UNITS[name]})"] = v
        else:
            parts = _PARTS.get(name, ())
            for j in range(v.shape[1]):
                label = parts[j] if j < len(parts) else f"{name}{j + 1}"
                cols[f"{hand}{label} ({CSV_UNITS[name]})"] = v[:, j]
    with atomic_output(path, option, newline="") as f:
        w = csv.writer(f)
        w.writerow(list(cols))
        for i in range(len(cols["t (s)"])):
            w.writerow([repr(float(c[i])) for c in cols.values()])


def capture_json(result) -> dict:
    d = result.as_dict()
    d.pop("energy")
    return d


def run(args) -> int:
    from ..capture.run import capture
    from ..progress import working
    from .draw import animation_kw, check_animation_options
    from .output import MPa, kN, wrote

    check_figure(args)
    check_animation_options(args)
    if args.envelope:
        return _envelope(args)
    for dest in ("offset_range", "out", "scheduler", "velocity_range"):
        if dest in args.given:
            raise InputError(f"--{dest.replace('_', '-')}: only with --envelope")
    offset = None if args.offset is None else _pair(args.offset, "--offset")
    velocity = None if args.velocity is None else _pair(args.velocity, "--velocity")
    if args.csv is not None:
        from ..outdir import check_file

        check_file(args.csv, "--csv")
    guard = None
    if args.animate is not None:  # the frame count from the known duration, before the work
        from ..capture.run import MAX_DURATION
        from ..mechanism_view.animate import frames_guard

        guard = frames_guard(args.speed, args.fps, args.duration, MAX_DURATION)
    design = load_design(args.design)
    with working("capturing the stand"):
        r = capture(design, pipe=args.pipe, offset=offset, velocity=velocity, sequence=args.sequence,
                    stand_length=args.stand_length, centre_tolerance=args.centre_tolerance, duration=args.duration,
                    drive=args.drive, fixed=args.pipe_fixed, friction=not args.no_friction, dt=args.dt, progress=guard)
    if args.plot is not None:
        from ..capture.plots import capture_figure

        capture_figure(r, args.plot, dpi=args.dpi)
        wrote(args.plot, args)
    if args.csv is not None:
        write_csv(r, args.csv)
        wrote(args.csv, args)
    if args.animate is not None:
        from ..capture.plots import animate_capture

        animate_capture(r, design, args.animate, **animation_kw(args))
        wrote(args.animate, args)
    if args.json:
        print_json(capture_json(r))
        return 0
    sm = r.summary()
    st = r.stand
    print(f"capture of a {r.pipe} stand, {st.length:g} m, {st.mass:.5g} kg ({r.drive} drive"
          + (", pipe fixed" if r.fixed else "") + f"), {r.t[-1]:.4g} s")
    print("  sequence: " + ("none (every hand open)" if not r.sequence else "; ".join(s.describe() for s in r.sequence)))
    for h, d in sm["hands"].items():
        ev = ", ".join(f"{k} {d[k + '_s']:.4g} s" for k in ("contact", "centred", "stopped")
                       if d[k + "_s"] is not None) or "no event"
        peaks = ", ".join(f"claw {j + 1} {kN(c['peak_contact_force_N'])} at {c['peak_time_s']:.4g} s"
                          for j, c in enumerate(d["claws"]))
        start = "never started" if d["start_s"] is None else f"started {d['start_s']:.4g} s"
        print(f"  {h} ({d['height_m']:.4g} m below the elevator): {start}; {ev}")
        print(f"    peak contact force: {peaks}; final centring error {d['final_centring_error_m'] * 1e3:.4g} mm")
        if "peak_pressure_bore_Pa" in d:
            print(f"    peak pressures: bore {MPa(d['peak_pressure_bore_Pa'])}, annulus {MPa(d['peak_pressure_annulus_Pa'])}")
    for s in r.supplies:
        print("  " + supply_line(s))
    if sm["clamping_hand"] is not None:
        print(f"  {sm['clamping_hand']}: clamping force {kN(sm['final_clamp_force_N'])} at the end, the static clamp "
              f"{kN(sm['static_clamp_force_N'])} (at {MPa(sm['static_clamp_pressure_Pa'])} on the bore)")
        print("  captured: " + (f"yes, clamped at t = {sm['time_to_clamp_s']:.4g} s" if sm["captured"] else
                                f"no: {sm['reason']}"))
    e = r.energy
    print(f"  energy: cylinder work {e['cylinder_work_J']:.6g} J, seal loss {e['seal_loss_J']:.6g} J, gravity work "
          f"{e['gravity_work_J']:.6g} J = kinetic {e['kinetic_energy_J'] - e['initial_kinetic_energy_J']:.6g} J + "
          f"contact {e['contact_energy_J']:.6g} J + contact loss {e['contact_loss_J']:.6g} J + friction loss "
          f"{e['friction_loss_J']:.6g} J; residual {e['residual_J']:.3g} J")
    return 0


def supply_line(s) -> str:
    """One supply of the capture in a line (MPa): its lowest pressure and when, its overlaps, its volume balance."""
    from .output import MPa

    who = (f"supply '{s['name']}' shared by {', '.join(s['hands'])}" if s["shared"] else
           f"supply '{s['name']}' of {', '.join(s['hands'])}" if s["name"] else f"{s['hands'][0]}'s own supply")
    if s["kind"] == "ideal":
        return f"{who}: an ideal source at {MPa(s['pressure_setting_Pa'])}"
    text = (f"{who}: lowest {MPa(s['lowest_pressure_Pa'])} at {s['lowest_pressure_time_s']:.4g} s "
            f"(setting {MPa(s['pressure_setting_Pa'])})")
    if s["shared"]:
        ov = "; ".join(f"{o['start_s']:.4g}-{o['end_s']:.4g} s" for o in s["overlaps"]) or "none"
        vb = s["volume_balance"]
        text += (f"; hands moving at once: {ov}; volume: pump {vb['pump_delivery_m3'] * 1e3:.6g} L + discharge "
                 f"{vb['node_discharge_m3'] * 1e3:.6g} L = valves {vb['valve_inflow_m3'] * 1e3:.6g} L + bleed "
                 f"{vb['bleed_m3'] * 1e3:.6g} L + relief {vb['relief_m3'] * 1e3:.6g} L, residual "
                 f"{vb['residual_m3'] * 1e3:.3g} L")
    return text


def _envelope(args) -> int:
    from ..capture import envelope as E
    from ..progress import working
    from .output import kN, wrote

    for dest in ("offset", "velocity", "animate", "json", "csv"):
        if getattr(args, dest):
            raise InputError(f"--{dest}: not with --envelope (it takes --offset-range, --velocity-range)")
    if args.offset_range is None:
        raise InputError("--envelope: give --offset-range XLO:XHI:NX,YLO:YHI:NY (m)")
    if args.out is not None:
        from ..outdir import check_file

        check_file(args.out, "--out")
        if not str(args.out).lower().endswith((".parquet", ".csv")):
            from ..errors import shown_path

            raise InputError(f"--out: the envelope is written as Parquet or CSV: name it FILE.parquet or FILE.csv, "
                             f"got {shown_path(args.out)}")
    offs = E.parse_range(args.offset_range, "--offset-range")
    vels = E.parse_range(args.velocity_range, "--velocity-range")
    design = load_design(args.design)
    n = len(E.grid(offs, vels))
    with working(f"capturing from {n} starting states"):
        cols = E.envelope(design, offs, vels, scheduler=args.scheduler, pipe=args.pipe, sequence=args.sequence,
                          stand_length=args.stand_length, centre_tolerance=args.centre_tolerance,
                          duration=args.duration, drive=args.drive, fixed=args.pipe_fixed,
                          friction=not args.no_friction, dt=args.dt)
    if args.out is not None:
        E.write_rows(cols, args.out)
        wrote(args.out, args)
    if args.plot is not None:
        E.envelope_figure(cols, args.plot, dpi=args.dpi, title=f"capture envelope, {args.pipe} stand")
        wrote(args.plot, args)
    cap = int(cols["captured"].sum())
    print(f"capture envelope of a {args.pipe} stand: {cap} of {n} starting states captured; peak contact force "
          f"{kN(float(cols['peak_contact_force_N'].min()))} to {kN(float(cols['peak_contact_force_N'].max()))}")
    return 0
