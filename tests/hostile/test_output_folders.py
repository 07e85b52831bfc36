"""Output folders are the user's: only our own files are written, atomically, never through a link."""

import os

import pytest

from pipeclamp.errors import InputError
from pipeclamp.outdir import OWNED, OutputFolder, write_file

from hostile import cli, cli_inline


def test_a_new_folder_records_what_it_owns(tmp_path):
    with OutputFolder(tmp_path / "o") as out:
        out.write("a.txt", b"A")
        out.write("sub/b.txt", b"B")
    assert (tmp_path / "o" / OWNED).exists()
    again = OutputFolder(tmp_path / "o")  # ours: accepted
    assert again.foreign() == []


def test_a_folder_with_foreign_files_is_refused_and_force_leaves_them_alone(tmp_path):
    folder = tmp_path / "o"
    folder.mkdir()
    (folder / "notes.txt").write_text("mine")
    with pytest.raises(InputError, match=r"holds 1 file\(s\) pipeclamp did not write \(such as 'notes.txt'\)"):
        OutputFolder(folder)
    with OutputFolder(folder, force=True) as out:
        out.write("a.txt", b"A")
        with pytest.raises(InputError, match="will not overwrite 'notes.txt'"):
            out.write("notes.txt", b"overwritten")
    assert (folder / "notes.txt").read_text() == "mine"


def test_a_planted_link_is_never_followed(tmp_path):
    target = tmp_path / "precious"
    target.write_text("keep")
    with OutputFolder(tmp_path / "o") as out:
        out.write("pipeclamp.h", b"old")
    link = tmp_path / "o" / "pipeclamp.h"
    link.unlink()
    link.symlink_to(target)
    with pytest.raises(InputError, match="did not write"):
        OutputFolder(tmp_path / "o")
    with OutputFolder(tmp_path / "o", force=True) as out:
        out.write("pipeclamp.h", b"new")
    assert target.read_text() == "keep"
    assert not link.is_symlink() and link.read_bytes() == b"new"


def test_a_linked_subfolder_is_not_written_through(tmp_path):
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (tmp_path / "o").mkdir()
    (tmp_path / "o" / "c").symlink_to(elsewhere)
    out = OutputFolder(tmp_path / "o", force=True)
    with pytest.raises(InputError, match="not a folder of ours"):
        out.write("c/pipeclamp.h", b"x")
    assert list(elsewhere.iterdir()) == []


@pytest.mark.parametrize("path, pattern", [("", "give a folder, not an empty string"), ("FILE", "is a file, not a folder"),
                                           ("FILE/sub", "cannot be created")])
def test_bad_output_folders(tmp_path, path, pattern):
    (tmp_path / "FILE").write_text("x")
    with pytest.raises(InputError, match=pattern):
        OutputFolder(str(tmp_path / path) if path else "")


def test_writes_leave_no_temporary_files(tmp_path):
    with OutputFolder(tmp_path / "o") as out:
        for i in range(5):
            out.write(f"f{i}", bytes(10_000))
    assert sorted(os.listdir(tmp_path / "o")) == sorted([OWNED] + [f"f{i}" for i in range(5)])
    write_file(tmp_path / "x.png", b"data", "--plot")
    assert sorted(os.listdir(tmp_path)) == ["o", "x.png"]


@pytest.mark.slow
def test_codegen_refuses_a_folder_of_someone_else(tmp_path):
    (tmp_path / "o").mkdir()
    (tmp_path / "o" / "Makefile").write_text("all:\n\techo mine\n")
    p = cli("codegen", "--out", tmp_path / "o")
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1 and "did not write" in p.stderr
    p = cli("codegen", "--out", tmp_path / "o", "--force")
    assert p.returncode == 2 and "will not overwrite 'Makefile'" in p.stderr
    assert (tmp_path / "o" / "Makefile").read_text() == "all:\n\techo mine\n"
    p = cli("codegen", "--out", tmp_path / "o2")
    assert p.returncode == 0
    assert cli("codegen", "--out", tmp_path / "o2").returncode == 0  # a folder of ours: rewritten


@pytest.mark.slow
def test_plot_writes_exactly_its_path(tmp_path):
    code, _, err = cli_inline(["simulate", "adjusting", "--plot", tmp_path / "fig"])
    assert code == 2 and "extension must be one of .png, .pdf, .svg" in err
    code, _, err = cli_inline(["simulate", "adjusting", "--plot", tmp_path / "fig.svg"])
    assert code == 0, err
    assert sorted(os.listdir(tmp_path)) == ["fig.svg"]
