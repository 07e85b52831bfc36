"""No silent wrong numbers from names, and no C symbol clashes."""

import re
import shutil
import subprocess

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pipeclamp.design import BUILTIN_LOOPS, load_design, parse_design, reference_design_text
from pipeclamp.errors import DesignError

#: Names the derivation uses for its own quantities, and some SymPy and Python ones.
INTERNAL = ["closure", "sdot", "sddot", "moment", "gamma1", "gamma2", "detJ", "invdetJ", "root", "sA", "sB", "cA", "cB",
            "dx", "dy", "dd", "e", "a", "b", "ax", "ay", "branch", "phi1", "phi2", "phi1_ref", "phi2_ref", "psiA", "psiB",
            "J11", "J22", "Phis1", "dpsiA_ds", "dphi1_ds", "d2phi1_ds2", "sdot2", "inv2dd", "t1", "z1", "F", "M",
            "g0", "g1", "m3", "S1", "r_pivot", "mu_static", "mu_dynamic", "v_stiction", "u1x", "w1", "K11", "N_guide",
            "F_half", "tauM", "E", "I", "N", "S", "Q", "O", "oo", "zoo", "nan", "lambda", "def", "None", "True",
            "design__l1", "params", "t", "x", "_x", "_v", "force", "force_paper"]

LOOP = """
[loops.renamed]
description = "the paper's eq1 loop with parameters of other names"
vectors = [
  {{ name = "arm", length = "{a}", angle = "p1" }},
  {{ name = "coupler", length = "{b}", angle = "p2 + {t}" }},
  {{ name = "rod", length = "s", angle = "0", sign = -1 }},
  {{ name = "offset", length = "{c}", angle = "pi/2 + 0*{t}", sign = -1 }},
]
"""


def renamed_design(a, b, c, t, hand_values=None):
    """The reference design whose master hand uses eq1 rewritten with parameters a, b, c (lengths), t (an angle)."""
    text = reference_design_text()
    head, rest = text.split("[hands.master]", 1)
    sec, tail = rest.split("[hands.positioning]", 1)
    sec = sec.replace('loop = "eq1"', 'loop = "renamed"', 1)
    sec = re.sub(r"^l1 =", f"{a} =", sec, flags=re.M)
    sec = re.sub(r"^l2 =", f"{b} =", sec, flags=re.M)
    sec = re.sub(r"^l3 =", f"{c} =", sec, flags=re.M)
    sec = sec.replace("\nstroke", f"\n{t} = 0.0\nstroke", 1)
    return parse_design(head + LOOP.format(a=a, b=b, c=c, t=t) + "[hands.master]" + sec + "[hands.positioning]" + tail)


def _outputs(prog, values):
    """Every output of a derived program, evaluated through CasADi at a few states."""
    import casadi as ca

    from pipeclamp_derive.casadi_export import program_to_function

    fn = program_to_function(prog)
    s = np.array([0.2, 0.205, 0.22, 0.2416])
    res = fn(s[None], 0.013 * np.ones((1, 4)), 0.2 * np.ones((1, 4)), np.ones((1, 4)), ca.DM(values))
    return np.vstack([np.asarray(r) for r in res])


ident = st.from_regex(r"[A-Za-z_][A-Za-z0-9_]{0,12}", fullmatch=True)
names = st.one_of(st.sampled_from(INTERNAL), ident).filter(lambda n: n not in ("s", "p1", "p2", "pi"))


@settings(max_examples=12, deadline=None)
@given(st.lists(names, min_size=4, max_size=4, unique=True))
@pytest.mark.slow
def test_renaming_loop_parameters_changes_no_output_bit(four):
    """The derivation of the renamed loop gives every output bit for bit as the original names do."""
    from pipeclamp.params import parameter_keys, parameter_vector
    from pipeclamp_derive.state_program import loop_program

    try:
        d = renamed_design(*four)
    except DesignError as exc:  # a name refused at load, in one line naming it
        assert any(n in str(exc) for n in four) and "\n" not in str(exc)
        return
    ref = renamed_design("la", "lb", "lc", "th").hand("master")
    h = d.hand("master")
    out = []
    for hand in (ref, h):
        prog = loop_program(hand.loop)
        keys = parameter_keys(prog.parameter_entries())
        out.append(_outputs(prog, parameter_vector(hand, keys)))
    assert np.array_equal(out[0], out[1])


@pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler")
@pytest.mark.parametrize("backend", ["c", "casadi"])
@pytest.mark.slow
@pytest.mark.xdist_group("internal-names")  # both derive the same renamed loop types: in one worker, once
def test_internal_names_give_the_same_numbers_end_to_end(backend, monkeypatch):
    from pipeclamp.compiled import reset_backends

    monkeypatch.setenv("PIPECLAMP_BACKEND", backend)
    reset_backends()
    try:
        plain = renamed_design("la", "lb", "lc", "th").hand("master")
        for four in (("closure", "sdot", "e", "gamma1"), ("detJ", "root", "sA", "branch"), ("dx", "moment", "a", "phi1_ref")):
            h = renamed_design(*four).hand("master")
            s = np.linspace(*h.stroke, 7)
            a, b = (x.state(s, sdot=0.013, sddot=0.2, moment=1.5) for x in (plain, h))
            for k in ("phi1", "phi2", "dphi1", "dphi2", "ddphi1", "ddphi2", "force", "force_paper"):
                assert np.array_equal(getattr(a, k), getattr(b, k)), (four, k)
            mb = [x.state(s, sdot=0.013, sddot=0.2, moment=1.5, model="multibody") for x in (plain, h)]
            assert np.array_equal(mb[0].force, mb[1].force) and np.array_equal(mb[0].reactions.pivot, mb[1].reactions.pivot)
        ref = load_design().hand("master").state(np.linspace(0.2, 0.2416, 7), sdot=0.013, sddot=0.2, moment=1.5)
        assert np.allclose(a.phi2, ref.phi2, rtol=0, atol=1e-12) and np.allclose(a.force, ref.force, rtol=1e-12)
    finally:
        reset_backends()


@pytest.mark.parametrize("field", ["m1", "J1", "c1", "m_rod", "stroke", "loop", "cylinder", "pump_flow", "p1_start"])
def test_a_loop_parameter_named_like_a_hand_field_is_refused(field):
    text = reference_design_text() + (
        f'\n[loops.mine]\nvectors = [{{ length = "{field}", angle = "p1" }}, {{ length = "l2", angle = "p2" }},'
        ' { length = "s", angle = "0", sign = -1 }]\n'
    )
    text = text.replace('[hands.adjusting]\nloop = "eq3"', '[hands.adjusting]\nloop = "mine"')
    with pytest.raises(DesignError, match=rf"the parameter '{field}' of loop type 'mine' has the name of a hand field"):
        parse_design(text)


def _two_hands(a, b):
    text = reference_design_text()
    return text.replace("[hands.master]", f"[hands.{a}]").replace("[hands.positioning]", f"[hands.{b}]")


@pytest.mark.parametrize("a, b, named, ident", [
    ("Master", "master", ("hand 'Master'", "hand 'master'"), None),
    ("kernel_master", "master", ("hand 'kernel_master'", "hand 'master'"), "pipeclamp_kernel_master_eval"),
    ("master", "eq1_parametric", ("hand 'eq1_parametric'", "loop type 'eq1'"), "pipeclamp_kernel_eq1_parametric_full"),
    ("eq1", "positioning", ("hand 'eq1'", "loop type 'eq1'"), None),
    ("master", "EQ3", ("hand 'EQ3'", "loop type 'eq3'"), None),
    ("kernel_m", "m", ("hand 'kernel_m'", "hand 'm'"), "pipeclamp_kernel_m_eval"),
    ("kernels", "positioning", ("hand 'kernels'",), "pipeclamp_kernels_eval"),
    ("drive", "positioning", ("hand 'drive'",), "pipeclamp_drive_eval"),
    ("planner", "positioning", ("hand 'planner'",), "pipeclamp_planner_eval"),
])
def test_names_that_give_one_c_identifier_are_refused(a, b, named, ident):
    with pytest.raises(DesignError) as exc:
        parse_design(_two_hands(a, b))
    msg = str(exc.value)
    assert "\n" not in msg
    assert all(n in msg for n in named), msg
    if ident:
        assert ident in msg


@pytest.mark.parametrize("name", ["_x", "x_", "a__b", "x" * 41, "9x", "ma-ster", "mästr"])
def test_names_that_are_not_plain_c_identifiers_are_refused(name):
    text = reference_design_text().replace("[hands.master]", f'[hands."{name}"]')
    with pytest.raises(DesignError, match="name"):
        parse_design(text)


@pytest.mark.skipif(shutil.which("cc") is None or shutil.which("nm") is None, reason="no C compiler or nm")
@pytest.mark.slow
def test_the_name_list_covers_every_symbol_and_macro_of_the_library(tmp_path):
    """pipeclamp.cnames lists every identifier the generated library defines (else its clash check is blind)."""
    from pipeclamp.cnames import design_identifiers
    from pipeclamp.compiled import build_folder

    from hostile import ROOT

    folder = tmp_path / "c"
    shutil.copytree(ROOT / "generated" / "c", folder)
    build_folder(folder, force=True)
    nm = subprocess.run(["nm", "-g", "--defined-only", str(folder / "libpipeclamp.so")], capture_output=True, text=True)
    symbols = {line.split()[-1] for line in nm.stdout.splitlines() if line.strip()}
    macros = set()
    for header in folder.glob("*.h"):
        macros |= set(re.findall(r"^#define (\w+)", header.read_text(), re.M))
    d = load_design()
    known = design_identifiers(d.hands, BUILTIN_LOOPS)
    statics = set()
    for source in folder.glob("pipeclamp*.c"):
        text = source.read_text()
        statics |= set(re.findall(r"^static \w+ (pipeclamp_\w+)\(", text, re.M))
        for typedef in re.findall(r"^typedef [^;]*;", text, re.M):
            statics |= set(re.findall(r"\b(pipeclamp_\w+)", typedef))
    from pipeclamp.cnames import RESERVED_PREFIXES, loop_prefixes

    families = tuple(RESERVED_PREFIXES) + tuple(p for lp in BUILTIN_LOOPS for p in loop_prefixes(lp))

    def mine(ident):
        return ident in known or ident.upper().startswith(tuple(f.upper() for f in families))

    assert {x for x in symbols if not mine(x)} == set()
    assert {m for m in macros if not m.startswith("casadi_") and not mine(m)} == set()
    assert {x for x in statics if not mine(x)} == set()
