"""Whether a generated tree is up to date, without deriving anything.

``manifest.json`` of a tree written by ``pipeclamp derive`` records, under ``tree``, the key of what
went into it (the design's whole content and name, the derivation's sources and version, the SymPy
and CasADi versions) and the SHA-256 of every file written. A tree whose key matches and whose
files all hold their recorded bytes is up to date: ``derive`` then says so in one line. This module
imports neither SymPy nor CasADi, so the check is cheap.
"""

from __future__ import annotations

import hashlib
import json
import os
from importlib.metadata import version
from pathlib import Path

from pipeclamp.cache import derive_fingerprint, key_of

from . import DERIVE_VERSION, LIBRARY_VERSION

MANIFEST = "manifest.json"


def tree_key(design) -> str:
    """The key of the generated tree of ``design``."""
    return key_of("derive-tree", DERIVE_VERSION, LIBRARY_VERSION, design.digest, os.path.basename(design.source), design.to_toml(),
                  derive_fingerprint(), version("sympy"), version("casadi"))


def file_digests(folder: Path, files) -> dict[str, str]:
    """SHA-256 of each of ``files`` (relative paths) in ``folder``."""
    return {rel: hashlib.sha256((Path(folder) / rel).read_bytes()).hexdigest() for rel in sorted(files)}


def up_to_date(folder, design) -> bool:
    """Whether ``folder`` holds the generated tree of ``design``, every file as it was written."""
    folder = Path(folder)
    try:
        manifest = json.loads((folder / MANIFEST).read_text())
        tree = manifest["tree"]
        if tree["key"] != tree_key(design):
            return False
        files = tree["files"]
        if not isinstance(files, dict) or not files:
            return False
        for rel in files:
            if not isinstance(rel, str) or rel.startswith("/") or ".." in Path(rel).parts:
                return False
            p = folder / rel
            if p.is_symlink() or not p.is_file():
                return False
        return file_digests(folder, files) == files
    except (OSError, ValueError, KeyError, TypeError):
        return False
