"""The paper check: verdicts on the printed equations, and that the checker can tell a wrong equation."""

import json

import pytest
import sympy as sp

from pipeclamp_derive import paper as P
from pipeclamp_derive.checks import decide, homogeneity, match_rows
from pipeclamp_derive.paper_check import (
    DIFFERS,
    HOLDS,
    HOLDS_FRAME,
    _derived_loop,
    check_rows,
    find_frame,
)

from conftest import ROOT


@pytest.fixture(scope="module")
def report():
    return json.loads((ROOT / "generated" / "equations.json").read_text())


def test_every_equation_is_reported(report):
    keys = [e["key"] for e in report["equations"]]
    assert keys == [str(i) for i in range(1, 15)] + ["kinetic"]


def test_verdicts(report):
    v = {e["key"]: e["verdict"] for e in report["equations"]}
    for k in map(str, range(1, 12)):
        assert v[k] == HOLDS, k
    for k in ("12", "13", "14"):
        assert v[k] == HOLDS_FRAME, k
    assert v["kinetic"] == DIFFERS


def test_frame_of_eq12_is_named(report):
    e12 = next(e for e in report["equations"] if e["key"] == "12")
    assert "x-axis along the new y" in e12["frame"]
    assert "phi1 - phi2" in e12["frame"]


def test_kinetic_equation_differences_found(report):
    k = next(e for e in report["equations"] if e["key"] == "kinetic")
    text = " ".join(k["differences"])
    assert r"printed $J_1 + X m_3$, derived $J_1 + X^{2} m_3$" in text  # missing square
    assert r"\varphi_1^{2}$ (a bare angle, squared) stands where the derivation has $\dot{\varphi}_1^{2}" in text
    assert "sign flipped in the printed bracket" in text
    assert "missing from the printed bracket" in text and "R^{3}" in text
    assert "has no counterpart in the derivation" in text
    assert k["dimensions"].startswith("NOT homogeneous")
    assert k["corrected"] and "X^2" in k["corrected"]
    assert any("Cross-frame check" in n and "e-1" in n for n in k["notes"])


def test_eq13_branch_stated(report):
    e13 = next(e for e in report["equations"] if e["key"] == "13")
    assert any("master: on it" in n and "positioning: on it" in n for n in e13["notes"])


def test_table1_findings(report):
    t = {x["hand"]: x for x in report["table1"]}
    assert t["master"]["returns_to_start"] and t["adjusting"]["returns_to_start"]
    assert not t["positioning"]["returns_to_start"]
    assert t["positioning"]["difference"] == pytest.approx(-2.76e-3, abs=1e-9)
    assert "2.760 mm" in t["positioning"]["statement"]


def test_markdown_report_lists_every_verdict(report):
    md = (ROOT / "generated" / "equations.md").read_text()
    for e in report["equations"]:
        assert f"**Verdict: {e['verdict']}**" in md
    assert "$$" in md and "Table 1" in md


# ---- the checker itself can fail --------------------------------------------------------
def test_a_sign_error_in_eq5_is_caught():
    eq = P.printed("5")
    wrong = P.PrintedEquation("5", eq.title, eq.latex, rows=(sp.Eq(eq.rows[0].lhs, -eq.rows[0].rhs), eq.rows[1]))
    f = check_rows(wrong, _derived_loop("5")[1], "test")
    assert f.verdict == DIFFERS
    assert f.differences


def test_a_missing_term_in_eq7_is_caught():
    eq = P.printed("7")
    row = sp.Eq(eq.rows[1].lhs - P.l2 * sp.cos(P.phi2) * P.phi2dd, 0)  # drops the l2 cos(phi2) phi2dd term
    wrong = P.PrintedEquation("7", eq.title, eq.latex, rows=(eq.rows[0], row))
    assert check_rows(wrong, _derived_loop("7")[2], "test").verdict == DIFFERS


def test_eq2_in_the_eq12_frame_is_not_identity():
    frame, _, _ = find_frame(P.printed("12"), _derived_loop("2")[0])
    assert frame is not None and not frame.is_identity
    # and Eq. 2 itself is found in the identity frame
    frame2, _, _ = find_frame(P.printed("2"), _derived_loop("2")[0])
    assert frame2.is_identity


def test_a_wrong_eq12_has_no_frame():
    eq = P.printed("12")
    wrong = P.PrintedEquation("12", eq.title, eq.latex, rows=(sp.Eq(P.l3, P.l1 * sp.cos(P.phi1) + 2 * P.l2 * sp.cos(P.phi1 - P.phi2)), eq.rows[1]))
    frame, _, _ = find_frame(wrong, _derived_loop("2")[0])
    assert frame is None


def test_decide_symbolic_and_numeric():
    x = sp.Symbol("phi1", real=True)
    assert decide(sp.sin(x) ** 2 + sp.cos(x) ** 2, 1).equal
    d = decide(sp.sin(x) ** 2, sp.cos(x) ** 2)
    assert not d.equal and "counterexample" in d.method
    # differences below double precision are still found at 50 digits
    assert not decide(sp.sin(x) + sp.Rational(1, 10**20), sp.sin(x)).equal


def test_homogeneity():
    assert homogeneity([P.l1 * sp.cos(P.phi1) - P.s])["homogeneous"]
    assert not homogeneity([P.J1 * P.phi1dd + P.m3 * P.l1 * P.phi1dd])["homogeneous"]


def test_match_rows_order_and_sign():
    rows = (sp.Eq(P.l1, P.s), sp.Eq(P.l2, P.l3))
    assert match_rows(rows, [P.l3 - P.l2, P.s - P.l1]) is not None
    assert match_rows(rows, [P.l3 - P.l2, P.s - 2 * P.l1]) is None
