"""The state program of a loop type: its kinematics (Eq. 1-8) and the equivalent model (Eq. 9-11)."""

from __future__ import annotations

from pipeclamp.loop import LoopSpec

from .equivalent_model import add_equivalent_model
from .program import Program
from .symbolic_loop import SymbolicLoop


def loop_program(spec: LoopSpec, claws: int = 2) -> Program:
    """The full state program of a loop type: kinematics and the equivalent model."""
    return add_equivalent_model(SymbolicLoop(spec).kinematics_program(f"{spec.name}_state"), claws)
