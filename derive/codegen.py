"""C code for control code: CasADi kernels behind a documented C API.

``write_c(design, out)`` writes, into one folder:

* ``pipeclamp_kernels.c``/``.h``: CasADi's code generator output for every
  hand's specialized kernels (``pipeclamp_kernel_<hand>_eval``/``_full``) and
  every loop type's parametric kernel (``pipeclamp_kernel_<loop>_parametric``);
* ``pipeclamp.h``, ``pipeclamp.c``: the C API, rendered from
  ``templates/pipeclamp.h.j2`` and ``templates/pipeclamp.c.j2``;
* ``pipeclamp_planner.c``: the minimum-time planner (``templates/pipeclamp_planner.c.j2``, see
  :mod:`pipeclamp_derive.planner`), on its own ratio kernels;
* ``Makefile``, ``CMakeLists.txt``: static and shared library, the examples, install rules (headers,
  libraries, the pkg-config file ``pipeclamp.pc`` made from ``pipeclamp.pc.in``, and for CMake the
  exported target ``pipeclamp::pipeclamp`` with its package configuration; ``make install`` writes
  that package from ``pipeclampConfig.cmake.in`` and ``pipeclampConfigVersion.cmake.in``);
* ``example.c``: a control loop calling ``pipeclamp_<hand>_eval``;
* ``pipeclamp_drive.h``, ``pipeclamp_drive.c``: the hydraulic drive's plant (right-hand side,
  Jacobian, implicit step, feedforward, omega_h), from ``templates/pipeclamp_drive.*.j2`` (see
  :mod:`.codegen_drive`); ``example_drive.c``: a position controller closing the loop on it;
* ``pipeclamp_sweep.h``, ``pipeclamp_sweep.c``: batch entries for design studies (many geometries
  of a loop type per call), from ``templates/pipeclamp_sweep.*.j2`` (see :mod:`.codegen_sweep`);
* ``README.md``: what the folder is, how to build, install, link and call it from C and C++, the
  status codes and every function with its units (``templates/README.md.j2``);
* ``manifest.json``: what produced the folder, and each hand's digest.

Everything is a pure function of the design and the derive version: no time
stamps, no absolute paths, so regenerating gives the same bytes.
"""

from __future__ import annotations

import json
import os
import re
import tempfile
from dataclasses import dataclass
from pathlib import Path

from pipeclamp.outdir import OutputFolder

import casadi as ca

from pipeclamp.params import parameter_keys, parameter_vector
from pipeclamp.state import FIELDS

from . import DERIVE_VERSION, LIBRARY_VERSION
from .artifacts import ensure, tool_versions
from .codegen_drive import drive_common_context, drive_hand_context, drive_loop_context
from .codegen_sweep import sweep_common_context, sweep_loop_context
from .drive_io import MOMENT_MEANING
from .planner import hand_planner, loop_planner
from .specialize import FULL_OUT, STATE_OUT, hand_functions
from .writers import DesignText, c_double, environment

KERNELS = "pipeclamp_kernels"
#: The hands' kernels: a translation unit of their own, so that a change of a design's numbers leaves
#: the loop types' kernels (the larger part) byte for byte as they were (a build cache keeps them).
HAND_KERNELS = "pipeclamp_kernels_hands"
#: The files rendered from templates, ``X.j2`` -> ``X``.
RENDERED = ("pipeclamp.h", "pipeclamp.c", "pipeclamp_planner.c", "Makefile", "CMakeLists.txt", "example.c",
            "pipeclamp_drive.h", "pipeclamp_drive.c", "example_drive.c", "pipeclamp_sweep.h", "pipeclamp_sweep.c",
            "pipeclamp.pc.in", "pipeclampConfig.cmake.in", "pipeclampConfigVersion.cmake.in", "README.md")
#: The library's C sources, in link order (the hands' kernels where there are hands).
SOURCES = ("pipeclamp.c", "pipeclamp_planner.c", "pipeclamp_drive.c", "pipeclamp_sweep.c", f"{KERNELS}.c",
           f"{HAND_KERNELS}.c")
#: The return codes of the C API: macro, value, meaning, and where it is defined ("api": the top of
#: pipeclamp.h, "planner": its planner section, "drive": pipeclamp_drive.h). The headers' #defines and
#: the README's table are rendered from this one list.
STATUS_CODES = (
    ("PIPECLAMP_OK", 0, "done: the outputs are written", "api"),
    ("PIPECLAMP_E_NOT_FINITE", -1, "an input (or a parameter) is NaN or infinite", "api"),
    ("PIPECLAMP_E_STROKE", -2, "s is outside the hand's stroke [PIPECLAMP_<HAND>_S_MIN, PIPECLAMP_<HAND>_S_MAX]", "api"),
    ("PIPECLAMP_E_NO_CLOSURE", -3, "the loop cannot close at this s (only possible with the parametric functions)", "api"),
    ("PIPECLAMP_E_PARAM", -4, "an argument is invalid: a NULL pointer, a count, leading dimension or increment out "
     "of range (ld < n), branch not +1 or -1, or a length not positive", "api"),
    ("PIPECLAMP_E_RANGE", -5, "the inputs are finite but a result is not (an overflow: an input far too large)", "api"),
    ("PIPECLAMP_E_SOLVER", -6, "the implicit step's Newton matrix was singular, or the step's result is not finite",
     "drive"),
    ("PIPECLAMP_E_INFEASIBLE", -7, "the limits cannot make the move (pipeclamp_<hand>_min_time)", "planner"),
    ("PIPECLAMP_E_LIMITS", -8, "a limit is out of its range (pipeclamp_<hand>_min_time)", "planner"),
)
#: The inputs of every eval function, in order.
EVAL_INPUTS = ("s", "sdot", "sddot", "moment")

def _quiet_unused(code: str) -> str:
    """Mark the work-array and memory arguments of CasADi's entry points as used.

    CasADi's entry points share one signature, ``(arg, res, iw, w, mem)``;
    scalar kernels leave some of it unused, which -Wextra reports. A cast to
    void says that on purpose, so the code compiles cleanly with -Werror.
    """
    sig = r"(\(const casadi_real\*\* arg, casadi_real\*\* res, casadi_int\* iw, casadi_real\* w, int mem\)\s*\{\n)"
    code = re.sub(sig, r"\1  (void)arg; (void)res; (void)iw; (void)w; (void)mem;\n", code)
    return re.sub(r"(_release\(int mem\)\s*\{\n)", r"\1  (void)mem;\n", code)


@dataclass
class _Kernel:
    name: str
    sz_arg: int
    sz_res: int
    sz_iw: int
    sz_w: int

    @classmethod
    def of(cls, f: ca.Function) -> "_Kernel":
        return cls(f.name(), max(1, f.sz_arg()), max(1, f.sz_res()), max(1, f.sz_iw()), max(1, f.sz_w()))


def _c_double(x: float) -> str:
    """A double as a C literal (:func:`.writers.c_double`)."""
    return c_double(x)


def _loop_entry(art) -> dict:
    """The template context and C kernels of a loop type, from its artifact (:mod:`.artifacts`): CasADi alone."""
    spec, entry = art.spec, art.entry
    fn = art.function(entry["file"])
    n_params = len(entry["params"])
    derived = entry["derive"]
    if derived["special"]["params"] != entry["params"]:
        raise ValueError(f"loop '{spec.name}': the specialization template's parameters differ from the state function's")
    ins = [ca.SX.sym(n) for n in ("s", "sdot", "sddot", "moment")]
    p = ca.SX.sym("params", n_params)
    res = dict(zip(fn.name_out(), fn(*ins, p)))
    kernels = {}
    for suffix, outs in (("", STATE_OUT), ("_full", FULL_OUT)):
        out = ca.vertcat(*[res[o] for o in outs])
        kernels[suffix] = ca.Function(
            f"pipeclamp_kernel_{spec.name}_parametric{suffix}", [*ins, p], [out, res["closure"]],
            ["s", "sdot", "sddot", "moment", "params"], ["out", "closure"],
        )
    planner, ratio = loop_planner(spec.name, fn, n_params, derived["planner"])
    drive = entry["drive"]
    drive_fns = {role: art.function(drive[role]["file"]) for role in ("rhs", "jacobian", "omega_h", "feedforward")}
    drive_ctx, drive_kernels = drive_loop_context(spec.name, {**drive_fns, "params": drive["params"]}, _Kernel.of)
    sweep_ctx, sweep_kernels = sweep_loop_context(spec.name, art.function(derived["sweep"]["file"]), _Kernel.of)
    return {
        "name": spec.name,
        "digest": spec.digest,
        "description": DesignText(spec.description),
        # the batch entries of design sweeps last
        "functions": list(kernels.values()) + [ratio] + drive_kernels + sweep_kernels,
        "planner": planner,
        "kernel": _Kernel.of(kernels[""]),
        "kernel_full": _Kernel.of(kernels["_full"]),
        "params": [_template_param(e) for e in entry["params"]],
        "n_params": n_params,
        "drive": drive_ctx,
        "sweep": sweep_ctx,
    }


def _template_param(entry: dict) -> dict:
    """A parameter entry for the templates: a design parameter's name and meaning are design text."""
    if entry["source"] == "geometry":
        return {**entry, "name": DesignText(entry["name"]), "meaning": DesignText(entry["meaning"])}
    return entry


def build_context(hands_in, source: str, digest: str, extra_loops=(), artifacts=None) -> tuple[dict, tuple[list, list]]:
    """Template context and the CasADi functions to generate (the loop types', the hands') for the hands ``hands_in`` (and the loop
    types ``extra_loops``), from the loop types' artifacts (derived once per loop type,
    :mod:`.artifacts`): ``artifacts`` where the caller has them (a superset will do), else got here."""
    specs = {}
    for spec in [*extra_loops, *(h.loop for h in hands_in)]:
        specs.setdefault(spec.name, spec)
    by_name = {a.spec.name: a for a in artifacts or ()}
    if any(by_name.get(n) is None or by_name[n].spec.source != sp.source for n, sp in specs.items()):
        by_name, _ = ensure(list(specs.values()), paper=False)
    functions = []
    loops = {}
    for name in specs:
        loops[name] = _loop_entry(by_name[name])
        functions += loops[name]["functions"]
    hand_fns = []
    hands = []
    for h in hands_in:
        art = by_name[h.loop.name]
        derived = art.entry["derive"]
        hf = hand_functions(h, art.function(derived["special"]["file"]), derived["special"]["params"])
        planner, ratio = hand_planner(h, hf.full, FULL_OUT, derived["planner"], art.function(derived["planner"]["file"]))
        hand_fns += [hf.eval, hf.full, ratio]
        loop = loops[h.loop.name]
        values = parameter_vector(h, parameter_keys(loop["params"]))
        hands.append({
            "name": h.name,
            "upper": h.name.upper(),
            "loop": h.loop.name,
            "digest": h.digest,
            "s_min": _c_double(h.stroke[0]),
            "s_max": _c_double(h.stroke[1]),
            "eval": _Kernel.of(hf.eval),
            "full": _Kernel.of(hf.full),
            "planner": planner,
            "params": [{**p, "value": _c_double(v)} for p, v in zip(loop["params"], values)],
            "ranges": [
                {"angle": a, "mid": _c_double(r.mid), "half": f"{r.half:.6g}",
                 "degree": len(r.poly.coefficients) - 1 if r.poly else None}
                for a, r in zip(("phi1", "phi2"), hf.ranges)
            ],
            "drive": drive_hand_context(h, loop["drive"], _c_double),
        })
    outputs = [{"name": n, "unit": FIELDS[n][0], "meaning": FIELDS[n][1]} for n in FULL_OUT]
    ctx = {
        "generator": f"pipeclamp_derive {DERIVE_VERSION}",
        "casadi": tool_versions()[1],
        "sympy": tool_versions()[0],
        "design_source": DesignText(source),
        "design_digest": digest,
        "hands": hands,
        "loops": list(loops.values()),
        "state_outputs": outputs[: len(STATE_OUT)],
        "full_outputs": outputs,
        "inputs": [{"name": n, "unit": FIELDS[n][0], "meaning": MOMENT_MEANING if n == "moment" else FIELDS[n][1]}
                   for n in EVAL_INPUTS],
        "status_codes": [{"name": n, "value": v, "meaning": m, "group": g,
                          "header": "pipeclamp_drive.h" if g == "drive" else "pipeclamp.h"}
                         for n, v, m, g in STATUS_CODES],
        "version": LIBRARY_VERSION,
        "soversion": LIBRARY_VERSION.split(".")[0],
        "n_state": len(STATE_OUT),
        "n_full": len(FULL_OUT),
        "kernels_header": f"{KERNELS}.h",
        "kernels_source": f"{KERNELS}.c",
        "kernels_object": f"{KERNELS}.o",
        "hand_kernels": ({"header": f"{HAND_KERNELS}.h", "source": f"{HAND_KERNELS}.c", "object": f"{HAND_KERNELS}.o"}
                         if hands else None),
        **drive_common_context(),
        **sweep_common_context(),
        "drive_hand": next((h for h in hands if h["drive"]), None),
    }
    return ctx, (functions, hand_fns)


def kernel_sources(stem: str, functions, banner: str, guard: str) -> tuple[str, str]:
    """CasADi's C code of ``functions`` as one translation unit ``stem``.c / ``stem``.h (int indices,
    no export decoration, unused-variable warnings silenced), each file headed by the comment
    ``banner``, the header wrapped in the include guard macro ``guard``."""
    cg = ca.CodeGenerator(f"{stem}.c", {"with_header": True, "with_export": False, "casadi_int": "int", "verbose": False})
    for f in functions:
        cg.add(f)
    with tempfile.TemporaryDirectory() as tmp:
        cg.generate(tmp + os.sep)
        c = (Path(tmp) / f"{stem}.c").read_text()
        h = (Path(tmp) / f"{stem}.h").read_text()
    head = f"/* {banner} */\n"
    return head + _quiet_unused(c), head + f"#ifndef {guard}\n#define {guard}\n" + h + "#endif\n"


def _kernels_code(loop_functions, hand_functions) -> dict[str, str]:
    """CasADi's C of the loop types' kernels and (where there are hands) of the hands' kernels."""
    banner = "Generated by CasADi's code generator for pipeclamp (`pipeclamp codegen`); do not edit."
    c, h = kernel_sources(KERNELS, loop_functions, banner, "PIPECLAMP_KERNELS_H")
    files = {f"{KERNELS}.c": c, f"{KERNELS}.h": h}
    if hand_functions:
        c, h = kernel_sources(HAND_KERNELS, hand_functions, banner, "PIPECLAMP_KERNELS_HANDS_H")
        files.update({f"{HAND_KERNELS}.c": c, f"{HAND_KERNELS}.h": h})
    return files


def render(ctx: dict) -> dict[str, str]:
    """The C, Makefile and CMake files rendered from their templates (every value through its writer)."""
    env = environment(strict=True)
    names = [n for n in RENDERED if (ctx["hands"] or n != "example.c") and (ctx["drive_hand"] or n != "example_drive.c")]
    return {name: env.get_template(name + ".j2").render(**ctx) for name in names}


def write_c(design, out: OutputFolder, prefix: str = "", loops=None) -> list[str]:
    """Write the C library sources for ``design`` into the folder ``out`` (under ``prefix``); return the
    files. ``loops``: the loop types' artifacts where the caller has them (else they are got here)."""
    return write_c_hands(list(design), out, os.path.basename(design.source), design.digest, prefix=prefix,
                         artifacts=loops)


def write_c_hands(hands, out: OutputFolder, source: str, digest: str, loops=(), prefix: str = "",
                  artifacts=None) -> list[str]:
    """Write the C library sources for ``hands`` (and the loop types ``loops``) into the folder ``out``
    (``artifacts``: the loop types' artifacts, every loop's among them, where the caller has them)."""
    ctx, functions = build_context(hands, source, digest, loops, artifacts)
    loop_fns, hand_fns = functions
    files = {**_kernels_code(loop_fns, hand_fns), **render(ctx)}
    manifest = {
        "generator": ctx["generator"],
        "casadi": ctx["casadi"],
        "design": {"source": str(ctx["design_source"]), "digest": ctx["design_digest"]},
        "hands": {h["name"]: h["digest"] for h in ctx["hands"]},
        "loops": {lp["name"]: {"digest": lp["digest"], "params": lp["params"]} for lp in ctx["loops"]},
        "sources": [n for n in SOURCES if n in files],
    }
    files["manifest.json"] = json.dumps(manifest, indent=2, sort_keys=True) + "\n"
    for name, text in files.items():
        out.write(prefix + name, text.encode())
    return sorted(prefix + n for n in files)
