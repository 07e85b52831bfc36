"""Loading the generated CasADi functions of a loop type.

The functions of the built-in loop types ship in ``pipeclamp.generated`` (the
repository's ``generated/``). A loop type that a design file defines itself is
derived on first use into the cache (:mod:`pipeclamp.cache`), in a separate
Python process, so that the runtime never imports SymPy; later uses load the
verified cache entry, whose key covers the loop's whole description and the
derivation's sources. A stale generated tree is refused.
"""

from __future__ import annotations

import json
import subprocess
import sys
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING

from .cache import derive_fingerprint, key_of
from .cache import entry as cache_entry
from .errors import GeneratedCodeError
from .loop import LoopSpec
from .params import parameter_keys

if TYPE_CHECKING:  # CasADi is loaded when a function is first deserialized
    import casadi as ca


@dataclass(frozen=True)
class LoopFunctions:
    """A loop type's generated state function, the description of its inputs, and its role functions."""

    name: str
    state: ca.Function
    #: (source, name) of each parameter, in order (see :func:`pipeclamp.model.parameter_value`)
    params: tuple[tuple[str, str], ...]
    outputs: tuple[str, ...]
    entry: dict
    folder: Path

    def role(self, role: str) -> ca.Function:
        """The loop's function of one role: ``position`` (s -> phi1, phi2), ``velocity``,
        ``acceleration``, ``ratio``, ``force`` or ``state``; named inputs (..., params), named outputs."""
        roles = self.entry.get("roles", {})
        if role not in roles:
            raise GeneratedCodeError(f"loop '{self.name}' has no generated function '{role}' (roles: {', '.join(roles)})")
        return _deserialize(self.folder / roles[role]["file"], self.name)


def casadi_version() -> str:
    """CasADi's version, from its installed metadata (CasADi is not imported for it)."""
    from importlib.metadata import version

    return version("casadi")


def packaged_dir() -> Path:
    return Path(str(resources.files("pipeclamp.generated")))


def _read_manifest(folder: Path) -> dict | None:
    try:
        return json.loads((folder / "manifest.json").read_text())
    except (OSError, ValueError):
        return None


def _deserialize(path: Path, name: str) -> ca.Function:
    import casadi as ca

    try:
        return ca.Function.deserialize(path.read_text())
    except Exception as exc:  # noqa: BLE001 - CasADi raises RuntimeError with long text
        raise GeneratedCodeError(f"generated function for loop '{name}' cannot be loaded: {str(exc).splitlines()[0]}") from None


def _load(folder: Path, entry: dict, name: str) -> LoopFunctions:
    fn = _deserialize(folder / entry["file"], name)
    return LoopFunctions(
        name, fn, parameter_keys(entry["params"]), tuple(o["name"] for o in entry["outputs"]), entry, folder
    )


def _loop_entry(manifest: dict | None, name: str, where: Path) -> dict:
    try:
        entry = manifest["loops"][name]
        if not isinstance(entry, dict) or not isinstance(entry["file"], str) or not isinstance(entry["params"], list):
            raise TypeError
        return entry
    except (TypeError, KeyError):
        raise GeneratedCodeError(f"the generated functions of loop '{name}' in {where} are incomplete") from None


@lru_cache(maxsize=None)
def _functions(name: str, digest: str, source: str) -> LoopFunctions:
    packaged = _read_manifest(packaged_dir())
    if packaged and name in packaged.get("loops", {}):
        entry = packaged["loops"][name]
        if entry["digest"] == digest:
            return _load(packaged_dir(), entry, name)
        if name in ("eq1", "eq3"):
            raise GeneratedCodeError(
                f"generated functions of loop '{name}' are stale (digest {entry['digest']} != {digest}): "
                "run `pipeclamp derive` in the source tree"
            )
    key = key_of("loop-functions", name, source, derive_fingerprint(), casadi_version())
    folder = cache_entry("loops", name, key, lambda tmp: _derive_into(tmp, name, source))
    return _load(folder, _loop_entry(_read_manifest(folder), name, folder), name)


def _derive_into(folder: Path, name: str, source: str) -> None:
    from .progress import working

    cmd = [sys.executable, "-m", "pipeclamp_derive", "loop", "--name", name, "--out", str(folder)]
    try:
        with working(f"deriving loop '{name}' (first use, then cached)"):
            proc = subprocess.run(cmd, input=source, text=True, capture_output=True, timeout=600)
    except (OSError, subprocess.TimeoutExpired) as exc:
        raise GeneratedCodeError(f"deriving loop '{name}' failed: {exc}") from None
    if proc.returncode != 0:
        last = (proc.stderr.strip().splitlines() or ["no message"])[-1]
        raise GeneratedCodeError(f"deriving loop '{name}' failed: {last}")


def loop_functions(spec: LoopSpec) -> LoopFunctions:
    """The generated functions of ``spec`` (packaged, cached, or derived now)."""
    return _functions(spec.name, spec.digest, spec.source)


@lru_cache(maxsize=None)
def _multibody(name: str, digest: str, source: str):
    fns = _functions(name, digest, source)
    entry = fns.entry.get("multibody") or {}
    if "file" not in entry:
        raise GeneratedCodeError(f"loop '{name}' has no multibody model: {entry.get('unavailable', 'not generated')}")
    return _deserialize(fns.folder / entry["file"], name), list(parameter_keys(entry["params"]))


def multibody_function(spec: LoopSpec):
    """(CasADi Function, parameter names) of the loop's multibody model."""
    return _multibody(spec.name, spec.digest, spec.source)


@dataclass(frozen=True)
class DriveFunctions:
    """A loop type's generated hydraulic drive (see :mod:`pipeclamp.drive`): the right-hand side
    ``rhs``, its ``jacobian``, ``omega_h`` over the stroke and the ``feedforward`` (inverse)
    model, with the names of their parameters and the manifest ``entry`` (units, meanings)."""

    rhs: ca.Function
    jacobian: ca.Function
    omega_h: ca.Function
    feedforward: ca.Function
    #: (source, name) of each parameter (sources: geometry, hand, drive)
    params: tuple[tuple[str, str], ...]
    entry: dict
    #: a pump's supply on its own, for hands that share one (p_supply, q_pump, q_valves, params) and the
    #: (source, name) of its parameters (:func:`pipeclamp_derive.drive.supply_program`)
    supply: ca.Function | None = None
    supply_params: tuple[tuple[str, str], ...] = ()


@lru_cache(maxsize=None)
def _drive(name: str, digest: str, source: str) -> DriveFunctions:
    fns = _functions(name, digest, source)
    entry = fns.entry.get("drive")
    if entry is None and fns.folder != packaged_dir():
        # derived into the cache before the drive existed: derive again
        _derive_into(fns.folder, name, source)
        entry = ((_read_manifest(fns.folder) or {}).get("loops", {}).get(name) or {}).get("drive")
    if entry is None:
        raise GeneratedCodeError(f"loop '{name}' has no generated drive functions: run `pipeclamp derive`")
    loaded = {role: _deserialize(fns.folder / entry[role]["file"], name)
              for role in ("rhs", "jacobian", "omega_h", "feedforward")}
    supply, supply_params = None, ()
    if "supply" in entry:
        supply = _deserialize(fns.folder / entry["supply"]["file"], name)
        supply_params = parameter_keys(entry["supply"]["params"], ("drive",))
    return DriveFunctions(**loaded, params=parameter_keys(entry["params"], ("geometry", "hand", "drive")), entry=entry,
                          supply=supply, supply_params=supply_params)


def drive_functions(spec: LoopSpec) -> DriveFunctions:
    """The generated hydraulic-drive functions of ``spec`` (packaged, cached, or derived now)."""
    return _drive(spec.name, spec.digest, spec.source)
