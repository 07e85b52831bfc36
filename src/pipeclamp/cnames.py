"""The C identifiers that the generated library defines for each hand and loop type.

The generated C names its functions and macros after the design's hands and loop types
(``pipeclamp_<hand>_eval``, ``PIPECLAMP_<HAND>_S_MIN``, ``pipeclamp_<loop>_eval_parametric``,
the CasADi kernels ``pipeclamp_kernel_<hand>_eval`` and their helpers, ...). Two names of a
design that would give one identifier, in any letter case (macros are upper case), would make one
hand call another's code or use another's stroke. :func:`check_clashes` refuses such a design when
it is loaded, naming both. This module is the one list of those identifiers; a test checks it
against every symbol of a built library and every macro of its header.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping

from .errors import DesignError

#: The functions CasADi's code generator defines beside each kernel ``<kernel>``, as ``<kernel>_<suffix>``.
CASADI_SUFFIXES = (
    "alloc_mem", "init_mem", "free_mem", "checkout", "release", "incref", "decref", "n_in", "n_out",
    "default_in", "name_in", "name_out", "sparsity_in", "sparsity_out", "work", "work_bytes",
    "SZ_ARG", "SZ_RES", "SZ_IW", "SZ_W",
)
#: Prefixes of the library's own identifiers: CasADi names its helpers after the kernels' file
#: (``pipeclamp_kernels_sq``, ``pipeclamp_kernels_casadi_version``, ...); the drive's shared macros
#: and helpers (``PIPECLAMP_DRIVE_X_S``, ``pipeclamp_drive_solve``, ...); the planner's shared helpers
#: and types (``pipeclamp_planner_run``, ``pipeclamp_planner_pass``, ...); the design sweep's shared
#: macros (``PIPECLAMP_SWEEP_N_OUT``, ``PIPECLAMP_SWEEP_OUT_SWING``, ``PIPECLAMP_SWEEP_OK``, ...).
RESERVED_PREFIXES = ("pipeclamp_kernels_", "pipeclamp_drive_", "pipeclamp_planner_", "pipeclamp_sweep_")
#: The planner's static functions per hand and per loop type: ``pipeclamp_<name>_planner_<role>``.
PLANNER_ROLES = ("backward", "brake", "model", "model1", "model4")
#: Prefixes of the identifiers of an FMU's own C (``pipeclamp fmu``: ``fmu.h``, ``fmu_core.c``, ``fmu_fmi2.c``,
#: ``fmu_fmi3.c``, ``fmu_model.c``, ``fmu_kernels.c``), fixed names that no design name can give (every
#: identifier named after a hand or loop type starts with ``pipeclamp_``), and of the FMI API it defines.
#: The rest of an FMU's C is the hand's library, whose identifiers are listed below.
FMU_PREFIXES = ("fmu", "FMU", "fmi2", "fmi3")
#: The functions of the drive's C API, per hand and per loop type: ``pipeclamp_<name>_drive_<role>``.
DRIVE_ROLES = ("rhs", "jacobian", "step", "init", "feedforward", "omega_h")
#: The functions of the design sweep's batch entries per loop type, ``pipeclamp_<loop>_sweep<role>``
#: (the public ones first, then the file's static helpers).
SWEEP_ROLES = ("", "_points", "_omega_h", "_min_time", "_check", "_at", "_force", "_angle", "_phi1", "_factor_min", "_one", "_omega",
               "_begin", "_bracket", "_finish")
#: Identifiers of the library that depend on no name of the design.
FIXED = (
    "PIPECLAMP_H", "PIPECLAMP_KERNELS_H", "PIPECLAMP_OK", "PIPECLAMP_E_NOT_FINITE", "PIPECLAMP_E_STROKE",
    "PIPECLAMP_E_NO_CLOSURE", "PIPECLAMP_E_PARAM", "PIPECLAMP_E_RANGE", "PIPECLAMP_EVAL_N", "PIPECLAMP_FULL_N",
    "pipeclamp_finite4", "pipeclamp_all_finite", "PIPECLAMP_E_SOLVER", "PIPECLAMP_E_INFEASIBLE", "PIPECLAMP_E_LIMITS",
    "pipeclamp_limits", "pipeclamp_plan", "PIPECLAMP_SWEEP_H", "pipeclamp_move_at", "pipeclamp_plan_synchronized",
    "pipeclamp_sync_move", "pipeclamp_check_n",
)
#: The outputs of the eval functions, each with a macro ``PIPECLAMP_OUT_<NAME>``.
OUTPUT_MACROS = ("PHI1", "PHI2", "DPHI1", "DPHI2", "DDPHI1", "DDPHI2", "FORCE", "FORCE_PAPER", "DPHI1_DS", "D2PHI1_DS2")


def _kernel(name: str) -> list[str]:
    return [name] + [f"{name}_{s}" for s in CASADI_SUFFIXES]


def hand_identifiers(hand: str) -> list[str]:
    """Every identifier the library defines for the hand ``hand``."""
    up = hand.upper()
    return [
        f"pipeclamp_{hand}_eval", f"pipeclamp_{hand}_eval_full", f"pipeclamp_{hand}_eval_n", f"pipeclamp_{hand}_params",
        f"PIPECLAMP_{up}_S_MIN", f"PIPECLAMP_{up}_S_MAX",
        *_kernel(f"pipeclamp_kernel_{hand}_eval"), *_kernel(f"pipeclamp_kernel_{hand}_full"),
        *(f"pipeclamp_{hand}_drive_{r}" for r in (*DRIVE_ROLES, "params")), f"PIPECLAMP_{up}_DRIVE_N_PARAMS",
        f"pipeclamp_{hand}_min_time", f"pipeclamp_{hand}_min_time_jerk", *_kernel(f"pipeclamp_kernel_{hand}_ratio"),
        *(f"pipeclamp_{hand}_planner_{r}" for r in PLANNER_ROLES),
    ]


def loop_identifiers(loop: str) -> list[str]:
    """Every identifier the library defines for the loop type ``loop`` (its parametric code)."""
    up = loop.upper()
    return [
        f"pipeclamp_{loop}_eval_parametric", f"pipeclamp_{loop}_eval_parametric_full",
        f"pipeclamp_{loop}_eval_parametric_n", f"pipeclamp_{loop}_check", f"PIPECLAMP_{up}_N_PARAMS",
        *_kernel(f"pipeclamp_kernel_{loop}_parametric"), *_kernel(f"pipeclamp_kernel_{loop}_parametric_full"),
        *(f"pipeclamp_{loop}_drive_{r}" for r in (*DRIVE_ROLES, "check", "stage", "eval", "jac", "rest")),
        f"PIPECLAMP_{up}_DRIVE_N_PARAMS",
        *(x for r in ("rhs", "jacobian", "feedforward", "omega_h") for x in _kernel(f"pipeclamp_kernel_{loop}_drive_{r}")),
        f"pipeclamp_{loop}_min_time_parametric", f"pipeclamp_{loop}_min_time_jerk_parametric", *_kernel(f"pipeclamp_kernel_{loop}_ratio_parametric"),
        *(f"pipeclamp_{loop}_planner_{r}" for r in PLANNER_ROLES),
        *(f"pipeclamp_{loop}_sweep{r}" for r in SWEEP_ROLES),
        *(x for r in ("point", "link", "force") for x in _kernel(f"pipeclamp_kernel_{loop}_sweep_{r}")),
    ]


def loop_prefixes(loop: str) -> list[str]:
    """Families of identifiers the library defines for the loop type ``loop``, by prefix (the index
    macros of the drive's parameters, ``PIPECLAMP_<LOOP>_DRIVE_P_<NAME>``)."""
    return [f"PIPECLAMP_{loop.upper()}_DRIVE_P_"]


def fixed_identifiers() -> list[str]:
    return [*FIXED, *(f"PIPECLAMP_OUT_{o}" for o in OUTPUT_MACROS)]


def check_clashes(hands: Iterable[str], loops: Iterable[str]) -> None:
    """Raise DesignError if two of the names ``hands`` and ``loops`` (hand and loop-type names) are the
    same but for letter case, or would give one C identifier (case-insensitively), or one of them
    gives an identifier of the library's own."""
    owners: dict[str, str] = {}
    for ident in fixed_identifiers():
        owners[ident.upper()] = "the library"
    named: dict[str, str] = {}
    hands, loops = list(hands), list(loops)
    entities = [(f"hand '{h}'", h, hand_identifiers(h)) for h in hands]
    entities += [(f"loop type '{lp}'", lp, loop_identifiers(lp)) for lp in loops]
    families = [(f"loop type '{lp}'", p.upper()) for lp in loops for p in loop_prefixes(lp)]
    for label, name, idents in entities:
        other = named.get(name.upper())
        if other is not None:
            raise DesignError(f"{label} and {other}: names that differ in letter case only name the same C functions and macros")
        named[name.upper()] = label
    for label, _, idents in entities:
        for ident in idents:
            if any(ident.upper().startswith(p.upper()) for p in RESERVED_PREFIXES):
                raise DesignError(f"{label}: would define the C identifier {ident}, which the library keeps for its "
                                  "own helpers; rename it")
            for owner, prefix in families:
                if owner != label and ident.upper().startswith(prefix):
                    raise DesignError(f"{label} and {owner}: both would define the C identifier {ident}; rename one")
            other = owners.get(ident.upper())
            if other is not None and other != label:
                raise DesignError(f"{label} and {other}: both would define the C identifier {ident}; rename one")
            owners[ident.upper()] = label


def design_identifiers(hands: Mapping[str, object], loops: Iterable[str]) -> set[str]:
    """Every identifier of a library for these hands and loop types (for the tests)."""
    out = set(fixed_identifiers())
    for h in hands:
        out.update(hand_identifiers(h))
    for lp in loops:
        out.update(loop_identifiers(lp))
    return out
