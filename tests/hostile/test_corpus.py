"""The hostile corpus (cases.toml): bad designs and command lines, each one line, the right status, no effect."""

import json
import os
import re
import tomllib

import pytest

from pipeclamp.design import parse_design, reference_design_text
from pipeclamp.errors import DesignError
from pipeclamp.compiled import reset_backends

from hostile import EXAMPLE, HERE, cli_inline

CASES = tomllib.loads((HERE / "cases.toml").read_text())
BASES = {"reference": reference_design_text(), "example": EXAMPLE.read_text()}


def _design_text(case) -> str:
    text = BASES[case.get("base", "reference")]
    for old, new in case["replace"]:
        assert text.count(old) >= 1, f"{case['name']}: {old!r} is not in the base design"
        text = text.replace(old, new, 1)
    return text


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """Hostile files too big or too odd to keep in the repository, made on the fly."""
    d = tmp_path_factory.mktemp("files")
    (d / "bad_utf8.toml").write_bytes(b"# \xff\xfe not UTF-8\n" + reference_design_text().encode())
    (d / "deep.toml").write_text("x = " + "[" * 5000 + "]" * 5000 + "\n")
    (d / "huge.toml").write_text(reference_design_text() + "#" * (1 << 20) + "\n")
    vec = ", ".join(f'{{ length = "l{i}", angle = "p1" }}' for i in range(100))
    (d / "many_vectors.toml").write_text(reference_design_text() + f"\n[loops.big]\nvectors = [{vec}]\n")
    text = reference_design_text()
    block = text[text.index("[hands.master]"):text.index("[hands.positioning]")]
    extra = "".join(block.replace("[hands.master", f"[hands.copy{i}") for i in range(37))
    (d / "many_hands.toml").write_text(text + "\n" + extra)
    with open(d / "big.csv", "wb") as f:
        f.write(b"t,force\n0,1\n")
        f.truncate(65 << 20)
    (d / "bad_utf8.csv").write_bytes(b"t,force\n0,\xff\n")
    return d


@pytest.mark.parametrize("case", CASES["design"], ids=[c["name"] for c in CASES["design"]])
def test_bad_design_is_refused_in_one_line(case, tmp_path):
    text = _design_text(case)
    with pytest.raises(DesignError) as exc:
        parse_design(text, "case.toml")
    msg = str(exc.value)
    assert "\n" not in msg and len(msg) < 400
    assert re.search(case["error"], msg), msg
    path = tmp_path / "case.toml"
    path.write_text(text)
    code, out, err = cli_inline(["eval", "master", "--s", "0.22", "--design", path])
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and err.startswith("pipeclamp: error: ") and "Traceback" not in err


#: Cases that run an optimization of seconds (a sequence of moves, the multibody model).
SLOW = ("optimize --sequence --plot", "optimize --sequence --model multibody")


@pytest.mark.parametrize("case", [pytest.param(c, marks=pytest.mark.slow) if " ".join(c["args"]).startswith(SLOW) else c
                                  for c in CASES["cli"]], ids=[" ".join(c["args"])[:70] for c in CASES["cli"]])
def test_command_line_case(case, tmp_path, files, monkeypatch):
    (tmp_path / "file.txt").write_text("not a folder")
    marker = tmp_path / "MARKER"
    args = [a.replace("@TMP@", str(tmp_path)).replace("@FILES@", str(files)).replace("@MARKER@", str(marker))
            for a in case["args"]]
    for k, v in case.get("env", {}).items():
        monkeypatch.setenv(k, v)
    before = sorted(os.listdir(tmp_path))
    reset_backends()  # the backend is chosen once per process: here, once per case
    try:
        code, out, err = cli_inline(args)
    finally:
        monkeypatch.undo()
        reset_backends()
    assert code == case["status"], err
    if case["stderr"]:
        assert len(err.strip().splitlines()) == 1, err
        assert re.search(case["stderr"], err), err
    else:
        assert err == "", err
    assert "Traceback" not in err and not marker.exists()
    if code != 0:
        assert sorted(os.listdir(tmp_path)) == before  # a refused command writes nothing
    for a in args:
        if a.startswith(str(tmp_path)) and a.endswith((".png", ".csv")) and code == 0:
            assert os.path.getsize(a) > 0  # the file asked for, at exactly its path
    if "--json" in args and code == 0:
        json.loads(out)  # valid JSON: no NaN, no Infinity
        assert "NaN" not in out and "Infinity" not in out


def test_help_documents_the_exit_statuses():
    code, out, _ = cli_inline(["--help"])
    assert code == 0
    flat = " ".join(out.split())
    for text in ("0 done", "2 bad input", "3 infeasible", "4 the solver failed"):
        assert text in flat
    code, out, _ = cli_inline(["optimize", "--help"])
    assert "3 infeasible" in " ".join(out.split())
