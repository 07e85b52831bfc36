"""The sources of a hand's FMU: model description, C, build description, documentation.

:func:`write_fmu_sources` writes, into a folder, everything of the FMU but its binary (which the
runtime compiles, :mod:`pipeclamp.fmu`):

* ``modelDescription.xml`` (``templates/fmu_model_description2.xml.j2`` or ``...3.xml.j2``): the
  variables, their units (``UnitDefinitions``), start values from the design, the model structure
  with the dependencies from the Jacobian's sparsity;
* ``sources/``: one shared FMI layer written once for every FMU (``fmu.h``, ``fmu_core.c`` and
  ``fmu_fmi2.c`` or ``fmu_fmi3.c``), this FMU's model file ``fmu_model.h``/``fmu_model.c``
  (variables, start values, parameter checks, the calls into the kernels), the model's CasADi
  kernels ``fmu_kernels.c``/``.h`` (:mod:`.fmu`), and for the valve drive the C library of the
  hand's loop type as ``pipeclamp codegen`` writes it (``pipeclamp_drive.c`` with its implicit step
  ``pipeclamp_<loop>_drive_step``, the kernels, the headers); FMI 3 also
  ``sources/buildDescription.xml``;
* ``documentation/index.html``: what the FMU holds and how it computes;
* ``fmu-build.json`` (not part of the FMU): the model identifier and the C files to compile.

The instantiation token (FMI 2's GUID) is a digest of everything else the FMU's text holds, so
the same hand, design and options always give the same token and the same bytes.
"""

from __future__ import annotations

import hashlib
import json
import math
import shlex
import tempfile
import uuid
from pathlib import Path

import casadi as ca
import sympy as sp

from pipeclamp.drive.parameters import drive_parameter_vector
from pipeclamp.outdir import OutputFolder
from pipeclamp.params import parameter_keys

from . import DERIVE_VERSION, LIBRARY_VERSION
from .codegen import _c_double, _Kernel, kernel_sources, write_c_hands
from .codegen_drive import POSITIVE
from .fmu import STATE_OUTPUTS, model_functions
from .writers import DesignText, environment

FMI_VERSIONS = (2, 3)
KINDS = ("me", "cs", "both")
#: The SI base units of every unit a variable may have: exponents of kg, m, s, rad.
UNITS = {
    "s": {"s": 1}, "m": {"m": 1}, "m/s": {"m": 1, "s": -1}, "m/s^2": {"m": 1, "s": -2}, "rad": {"rad": 1},
    "rad/s": {"rad": 1, "s": -1}, "1": {}, "1/s": {"s": -1}, "1/s^2": {"s": -2}, "N": {"kg": 1, "m": 1, "s": -2},
    "N*m": {"kg": 1, "m": 2, "s": -2}, "Pa": {"kg": 1, "m": -1, "s": -2}, "Pa/s": {"kg": 1, "m": -1, "s": -3},
    "kg": {"kg": 1}, "kg*m^2": {"kg": 1, "m": 2}, "m^2": {"m": 2}, "m^3": {"m": 3}, "m^3/s": {"m": 3, "s": -1},
    "m^3/(s*Pa)": {"kg": -1, "m": 4, "s": 1}, "Hz": {"s": -1}, "N/m": {"kg": 1, "s": -2}, "N*s/m": {"kg": 1, "s": -1},
    "m^3/s^2": {"m": 3, "s": -2}, "Pa*s/m^3": {"kg": 1, "m": -4, "s": -1}, "Pa*s^2/m^6": {"kg": 1, "m": -7},
}
#: The unit of a state's time derivative.
PER_SECOND = {"m": "m/s", "m/s": "m/s^2", "1": "1/s", "1/s": "1/s^2", "Pa": "Pa/s", "m^3/s": "m^3/s^2"}
#: States the FMU computes at the end of initialization unless they are set (initial="approx"), where
#: ``pipeclamp simulate`` starts its runs (fmu_model_initial in fmu_model.c.j2), and what the
#: description says of each.
_HOLD = ("; unless set, at the end of initialization the pressure that holds the rod at rest at s under the "
         "moment input, the lower chamber at tank pressure")
APPROX_STATES = {
    "valve": {
        "s": "; unless set, at the end of initialization the stroke start, or its end if the valve command u is "
             "then negative",
        "p_bore": _HOLD,
        "p_annulus": _HOLD,
        "p_line_bore": "; unless set, at the end of initialization the bore pressure",
        "p_line_annulus": "; unless set, at the end of initialization the annulus pressure",
    },
}
#: Co-simulation: the default relative tolerance of the internal integrator (parameter cs_tolerance).
CS_TOLERANCE = 1e-7
#: Nominal rod speed of the force-driven model: the stroke length per this time, s.
FORCE_SPEED_TIME = 1.0
TEMPLATES = {
    "sources/fmu.h": "fmu.h.j2",
    "sources/fmu_core.c": "fmu_core.c.j2",
    "sources/fmu_model.h": "fmu_model.h.j2",
    "sources/fmu_model.c": "fmu_model.c.j2",
    "documentation/index.html": "fmu_index.html.j2",
}
#: The files of the hand's C library an FMU of the valve drive holds.
LIBRARY = ("pipeclamp.h", "pipeclamp_drive.h", "pipeclamp_drive.c", "pipeclamp_kernels.h", "pipeclamp_kernels.c")
KERNELS = "fmu_kernels"
_TOKEN_PLACEHOLDER = "{00000000-0000-0000-0000-000000000000}"


def _check_kind(entry: dict) -> str:
    """How the model file checks a parameter (as the drive's C API does)."""
    if entry["source"] == "drive":
        return "positive" if entry["name"] in POSITIVE else ("" if entry["name"] in ("s_min", "s_max") else "nonnegative")
    if entry["source"] == "hand" and entry["name"] == "branch":
        return "branch"
    return "positive" if entry["unit"] in ("m", "kg", "kg*m^2") else ""


def _num(x: float) -> str:
    if not math.isfinite(x):
        raise ValueError(f"not a finite number: {x!r}")
    return _c_double(x)


def _variables(hand, mf, drive: str, kind: str, start_state, fmi: int) -> list[dict]:
    """Every variable of the FMU in value-reference order (0: time)."""
    out = [{"name": "time", "kind": "time", "index": 0, "vr": 0, "fmi_index": 1, "causality": "independent",
            "variability": "continuous", "initial": None, "start": None, "unit": "s", "description": "simulation time"}]

    def add(**v):
        v["vr"] = len(out)
        v["fmi_index"] = len(out) + 1
        out.append(v)
        return v

    keys = parameter_keys(mf.params, ("geometry", "hand", "drive"))
    values = drive_parameter_vector(hand, keys)
    v = {name: x for (src, name), x in zip(keys, values) if src == "drive"}
    length = hand.stroke[1] - hand.stroke[0]
    if drive == "valve":
        q_ref = v["Q_pump"] if v["Q_pump"] > 0 else v["Q_rated"]
        nominal = [length, v["Q_rated"] / v["A_bore"], 1.0, 2 * math.pi * v["bandwidth"], v["p_s"], v["p_s"], v["p_s"],
                   q_ref, v["p_s"], v["p_s"]]
    else:
        nominal = [length, length / FORCE_SPEED_TIME]
    states = []
    for i, (name, unit, meaning) in enumerate(mf.states):
        approx = name in APPROX_STATES.get(drive, ())
        states.append(add(name=name, kind="state", index=i, causality="output" if name in STATE_OUTPUTS else "local",
                          variability="continuous", initial="approx" if approx else "exact", start=_num(start_state[i]),
                          unit=unit, description=meaning + (APPROX_STATES[drive][name] if approx else ""),
                          nominal=_num(nominal[i])))
    for i, (name, unit, meaning) in enumerate(mf.states):
        add(name=f"der({name})", kind="derivative", index=i, causality="local", variability="continuous",
            initial="calculated", start=None, unit=PER_SECOND[unit], description=f"time derivative of {name}",
            state=states[i])
    for i, (name, unit, meaning) in enumerate(mf.inputs):
        add(name=name, kind="input", index=i, causality="input", variability="continuous", initial=None,
            start=_num(0.0), unit=unit, description=meaning)
    for i, (name, unit, meaning) in enumerate(mf.outputs):
        add(name=name, kind="output", index=i, causality="output", variability="continuous", initial="calculated",
            start=None, unit=unit, description=meaning)
    for i, (e, value) in enumerate(zip(mf.params, values)):
        geometry = e["source"] == "geometry"
        add(name=DesignText(f"geometry.{e['name']}") if geometry else e["name"], kind="parameter", index=i,
            causality="parameter", variability="fixed", initial="exact", start=_num(value), unit=e["unit"],
            description=DesignText(e["meaning"]) if geometry else e["meaning"], check=_check_kind(e))
    if kind in ("cs", "both"):
        add(name="cs_tolerance", kind="parameter", index=len(mf.params), causality="parameter", variability="fixed",
            initial="exact", start=_num(CS_TOLERANCE), unit="1", check="tolerance",
            description="co-simulation: relative error tolerance of the internal integrator per step "
                        "(an importer's smaller tolerance applies instead)")
    for x in out:
        if x["initial"] == "approx":
            x["calculated_at_init"] = True
        if x["unit"] not in UNITS:
            raise ValueError(f"variable {x['name']}: unit {x['unit']!r} has no definition")
    # dependencies of derivatives and outputs on the states and inputs (the Jacobian's sparsity)
    known = [x for x in out if x["kind"] == "state"] + [x for x in out if x["kind"] == "input"]
    n_x = len(mf.states)
    for x in out:
        row = None
        if x["kind"] == "derivative":
            row = mf.sparsity[x["index"]]
        elif x["kind"] == "output":
            row = mf.sparsity[n_x + x["index"]]
        elif x["kind"] == "state" and x["causality"] == "output":
            row = (x["index"],)
        if row is not None:
            deps = [known[c] for c in row]
            x["dependencies"] = " ".join(str(d["fmi_index"] if fmi == 2 else d["vr"]) for d in deps)
    return out


def _units(variables) -> list[dict]:
    used = sorted({v["unit"] for v in variables})
    order = ("kg", "m", "s", "rad")
    return [{"name": u, "base": [(k, UNITS[u][k]) for k in order if k in UNITS[u]]} for u in used]


def _kernels_code(mf) -> tuple[dict[str, str], dict]:
    c, h = kernel_sources(KERNELS, (mf.model, mf.jacobian), "Generated by CasADi's code generator for pipeclamp "
                          "(`pipeclamp fmu`): the FMU's model and its Jacobian; do not edit.", "FMU_KERNELS_H")
    files = {f"sources/{KERNELS}.c": c, f"sources/{KERNELS}.h": h}
    return files, {"model": _Kernel.of(mf.model), "jacobian": _Kernel.of(mf.jacobian)}


#: The design sources that name no design file: the embedded reference design, and a hand given alone
#: (``pipeclamp.fmu.export_fmu(hand, path)`` without ``design``).
_NO_DESIGN_FILE = ("<reference design>", "<hand>")


def fmu_command(hand: str, fmi: int, kind: str, drive: str, design_source: str, pipe=None) -> DesignText:
    """The command that writes this FMU, every option given (the output file aside, which is not part of
    what the FMU holds), as a shell would take it: ``pipeclamp fmu master --fmi 2 --kind both --drive
    valve [--design FILE]``. Design text (the design file's name): rendered through a writer."""
    args = ["pipeclamp", "fmu", hand, "--fmi", str(fmi), "--kind", kind, "--drive", drive]
    if pipe is not None:
        args += ["--pipe", str(pipe)]
    if design_source not in _NO_DESIGN_FILE:
        args += ["--design", design_source]
    return DesignText(shlex.join(args))


def fmu_context(hand, fmi: int, kind: str, drive: str, start_state, design_source: str,
                design_digest: str, pipe=None) -> tuple[dict, dict[str, str]]:
    """The template context of one FMU and the files that need no template (kernels, library); with a
    ``pipe`` (a catalogue name or an outside diameter, m) the claws press on it (its contact in the kernels)."""
    if fmi not in FMI_VERSIONS:
        raise ValueError(f"fmi: must be 2 or 3, got {fmi!r}")
    if kind not in KINDS:
        raise ValueError(f"kind: must be one of {', '.join(KINDS)}, got {kind!r}")
    contact = None
    if pipe is not None:
        from pipeclamp.contact.dynamics import contact_model

        contact = contact_model(hand, pipe)
    mf = model_functions(hand.loop, drive, hand.claws, contact)
    variables = _variables(hand, mf, drive, kind, start_state, fmi)
    files, kernels = _kernels_code(mf)
    if drive == "valve":
        with tempfile.TemporaryDirectory() as tmp:
            with OutputFolder(tmp) as lib:
                write_c_hands([], lib, design_source, design_digest, loops=[hand.loop])
            for name in LIBRARY:
                files[f"sources/{name}"] = (Path(tmp) / name).read_text()
    framework = "fmu_fmi2.c" if fmi == 2 else "fmu_fmi3.c"
    c_sources = ["fmu_core.c", framework, "fmu_model.c", f"{KERNELS}.c"] + (["pipeclamp_drive.c", "pipeclamp_kernels.c"]
                                                                            if drive == "valve" else [])
    by_kind = {k: [v for v in variables if v["kind"] == k] for k in ("state", "derivative", "input", "output", "parameter")}
    cs_tol = next((v["index"] for v in by_kind["parameter"] if v["name"] == "cs_tolerance"), -1)
    ctx = {
        "generator": f"pipeclamp_derive {DERIVE_VERSION}",
        "version": LIBRARY_VERSION,
        "casadi": ca.__version__,
        "sympy": sp.__version__,
        "design_source": DesignText(design_source),
        "design_digest": design_digest,
        "hand": hand.name,
        "hand_digest": hand.digest,
        "loop": hand.loop.name,
        "loop_description": DesignText(hand.loop.description),
        "command": fmu_command(hand.name, fmi, kind, drive, design_source, pipe),
        "drive": drive,
        "contact": contact is not None,
        "fmi": fmi,
        "me": kind in ("me", "both"),
        "cs": kind in ("cs", "both"),
        "model_identifier": f"pipeclamp_{hand.name}_{drive}",
        "model_name": f"pipeclamp_{hand.name}_{drive}",
        "variables": variables,
        "units": _units(variables),
        **{f"{k}s": v for k, v in by_kind.items()},
        "n_x": len(by_kind["state"]),
        "n_in": len(by_kind["input"]),
        "n_y": len(by_kind["output"]),
        "n_p": len(by_kind["parameter"]),
        "n_kernel_p": len(mf.params),
        "cs_tolerance_index": cs_tol,
        "kernels": kernels,
        "kernels_header": f"{KERNELS}.h",
        "c_sources": c_sources,
        "framework": framework,
        "stroke": (f"{hand.stroke[0]:.6g}", f"{hand.stroke[1]:.6g}"),
        "approx_states": [v for v in by_kind["state"] if v["initial"] == "approx"],
        "p_s_min": next(v["index"] for v in by_kind["parameter"] if v["name"] == "s_min"),
        "p_s_max": next(v["index"] for v in by_kind["parameter"] if v["name"] == "s_max"),
        "newton": 4,
        "token": _TOKEN_PLACEHOLDER,
    }
    return ctx, files


def render_fmu(ctx: dict, files: dict[str, str]) -> dict[str, str]:
    """Every text file of the FMU, the instantiation token a digest of all the others' content."""
    env = environment(strict=True)
    names = dict(TEMPLATES)
    names[f"sources/{ctx['framework']}"] = ctx["framework"] + ".j2"
    names["modelDescription.xml"] = f"fmu_model_description{ctx['fmi']}.xml.j2"
    if ctx["fmi"] == 3:
        names["sources/buildDescription.xml"] = "fmu_build_description.xml.j2"

    def render(token: str) -> dict[str, str]:
        c = {**ctx, "token": token}
        return {**files, **{rel: env.get_template(t).render(**c) for rel, t in names.items()}}

    draft = render(_TOKEN_PLACEHOLDER)
    digest = hashlib.sha256()
    for rel in sorted(draft):
        digest.update(rel.encode() + b"\0" + draft[rel].encode() + b"\0")
    token = "{" + str(uuid.UUID(bytes=digest.digest()[:16], version=4)) + "}"
    return render(token)


def write_fmu_sources(hand, out: OutputFolder, fmi: int, kind: str, drive: str, start_state,
                      design_source: str, design_digest: str, pipe=None) -> list[str]:
    """Write the FMU's files but its binary into ``out`` (see the module docstring); return them."""
    ctx, files = fmu_context(hand, fmi, kind, drive, start_state, design_source, design_digest, pipe)
    text = render_fmu(ctx, files)
    for rel, t in text.items():
        out.write(rel, t.encode())
    build = {"model_identifier": ctx["model_identifier"], "fmi": fmi, "sources": [f"sources/{s}" for s in ctx["c_sources"]],
             "files": sorted(text)}
    out.write("fmu-build.json", (json.dumps(build, indent=1, sort_keys=True) + "\n").encode())
    return sorted([*text, "fmu-build.json"])


def write_fmu_request(request: dict, out: OutputFolder, fmi: int, kind: str, drive: str) -> list[str]:
    """:func:`write_fmu_sources` for a request of the runtime (``python -m pipeclamp_derive fmu``): the hand
    as a design file of its own (``design``), its ``hand`` name and ``hand_digest``, the design's
    ``source`` name and ``digest``, the ``start`` state."""
    from pipeclamp.design import parse_design
    from pipeclamp.errors import GeneratedCodeError

    hand = parse_design(request["design"], "<fmu request>").hand(request["hand"])
    if hand.digest != request["hand_digest"]:
        raise GeneratedCodeError(f"hand '{hand.name}': its design file does not give the same hand back")
    start = [float(x) for x in request["start"]]
    return write_fmu_sources(hand, out, fmi, kind, drive, start, str(request["source"]), str(request["digest"]),
                             request.get("pipe"))
