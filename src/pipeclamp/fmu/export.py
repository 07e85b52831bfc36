"""``export_fmu``: a hand's FMU, from its derivation to the ``.fmu`` file.

1. The hand, as a design file of its own, goes to ``python -m pipeclamp_derive fmu`` (a separate
   process: SymPy and the code generation stay out of this runtime), which writes the model
   description, the C sources, the build description and the documentation into a temporary
   folder (``derive/codegen_fmu.py``).
2. The binary for this platform is compiled from those sources (:mod:`.binary`).
3. The archive is written to the path given, through a temporary file renamed into place, so an
   interrupted export leaves no half-written FMU.

The FMU's start values are where ``pipeclamp simulate`` starts its runs without a moment: the valve
drive at rest at the stroke start, the spool centred, the chambers at the pressures that hold the
hand (:meth:`pipeclamp.drive.Plant.initial_state`); the force-driven model at rest at the stroke
start. (At the end of initialization the valve drive's FMU computes s and the chamber pressures
again from its inputs, unless they are set, as ``pipeclamp simulate`` does: fmu_model.c.)
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType

from ..design import Design
from ..errors import GeneratedCodeError, InputError, printable, shown, shown_path
from ..outdir import check_file, write_file
from .binary import archive, compile_binary, fmi_headers, platform_folder

FMI_VERSIONS = (2, 3)
KINDS = ("me", "cs", "both")
DRIVES = ("valve", "force")
#: Longest a derivation of an FMU's sources may take, s.
DERIVE_TIMEOUT = 900


@dataclass(frozen=True)
class FmuExport:
    """What :func:`export_fmu` wrote: the file, its model identifier and options, the binary's path in
    the FMU, the file's size (bytes) and the seconds each stage took (``derive``, ``compile``, ``total``)."""

    path: Path
    model_identifier: str
    fmi: int
    kind: str
    drive: str
    binary: str
    size: int
    seconds: dict = field(default_factory=dict)

    def describe(self) -> str:
        kinds = {"me": "Model Exchange", "cs": "Co-Simulation", "both": "Model Exchange and Co-Simulation"}[self.kind]
        return (f"{printable(self.path)}: FMI {self.fmi}.0 {kinds}, {self.drive} drive, model identifier {self.model_identifier}, "
                f"binary {self.binary}, {self.size} bytes")


def _option(name: str, value, allowed):
    if value not in allowed:
        raise InputError(f"{name}: must be one of {', '.join(map(str, allowed))}, got {shown(value)}")
    return value


def _hand_design(hand) -> str:
    """A design file holding the hand alone (its supply, friction and loop type)."""
    if hand.hydraulics is None or hand.friction is None:
        raise InputError(f"hand '{hand.name}' has no hydraulic supply or friction data (they come from its design)")
    loops = {hand.loop.name: hand.loop}
    d = Design(MappingProxyType({hand.name: hand}), hand.hydraulics, hand.friction, MappingProxyType(loops), "<hand>")
    return d.to_toml()


def _catalogue_names() -> set:
    from ..pipes import names

    return set(names())


def start_state(hand, drive: str) -> list[float]:
    """The FMU's start state: that of ``pipeclamp simulate`` (module docstring)."""
    if drive == "force":
        return [float(hand.stroke[0]), 0.0]
    from ..drive.plant import Plant

    return [float(x) for x in Plant(hand).initial_state()]


def export_fmu(hand, path, fmi: int = 2, kind: str = "both", drive: str = "valve", design: Design | None = None,
               option: str = "--out", pipe=None) -> FmuExport:
    """Write the FMU of ``hand`` to ``path`` (a ``.fmu`` file name): FMI ``fmi`` (2 or 3), interfaces
    ``kind`` (``me``, ``cs`` or ``both``), ``drive`` ``valve`` (inputs u, moment) or ``force``
    (inputs force, moment); ``design`` names the design in the FMU's text (default: none); ``pipe`` (a
    catalogue name or an outside diameter, m): the claws press on that pipe, and the FMU's outputs gain
    ``clamp_force`` (N) and ``contact`` (1 touching, else 0)."""
    t0 = time.perf_counter()
    fmi = _option("fmi", fmi, FMI_VERSIONS)
    kind = _option("kind", kind, KINDS)
    drive = _option("drive", drive, DRIVES)
    target = check_file(path, option)
    if target.suffix.lower() != ".fmu":
        raise InputError(f"{option} {shown_path(target)}: an FMU's file name ends in .fmu")
    fmi_headers()
    platform_folder(fmi)
    request = {
        "design": _hand_design(hand),
        "hand": hand.name,
        "hand_digest": hand.digest,
        "source": os.path.basename(design.source) if design is not None else "<hand>",
        "digest": design.digest if design is not None else "",
        "start": start_state(hand, drive),
    }
    if pipe is not None:
        from ..contact.dynamics import contact_model

        hand.contact(pipe)  # a pipe the claws reach within the stroke (else one line: InfeasibleError)
        p = contact_model(hand, pipe).pipe
        request["pipe"] = p.name if p.name in _catalogue_names() else p.od
    with tempfile.TemporaryDirectory(prefix="pipeclamp-fmu-") as tmp:
        folder = Path(tmp) / "fmu"
        cmd = [sys.executable, "-m", "pipeclamp_derive", "fmu", "--fmi", str(fmi), "--kind", kind, "--drive", drive,
               "--out", str(folder)]
        try:
            proc = subprocess.run(cmd, input=json.dumps(request), text=True, capture_output=True, timeout=DERIVE_TIMEOUT)
        except (OSError, subprocess.TimeoutExpired) as exc:
            raise GeneratedCodeError(f"deriving the FMU of hand '{hand.name}' failed: {exc}") from None
        if proc.returncode != 0:
            last = (proc.stderr.strip().splitlines() or ["no message"])[-1].removeprefix("pipeclamp: error: ")
            raise GeneratedCodeError(f"deriving the FMU of hand '{hand.name}' failed: {last}")
        t1 = time.perf_counter()
        build = json.loads((folder / "fmu-build.json").read_text())
        binary, data = compile_binary(folder, build)
        t2 = time.perf_counter()
        files = {f: (folder / f).read_bytes() for f in build["files"]}
    files[binary] = data
    blob = archive(files)
    write_file(target, blob, option)
    seconds = {"derive": t1 - t0, "compile": t2 - t1, "total": time.perf_counter() - t0}
    return FmuExport(target, build["model_identifier"], fmi, kind, drive, binary, len(blob), seconds)
