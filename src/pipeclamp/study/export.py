"""One row of a study back as a design file (``pipeclamp sweep ... --export-design ROW --out best.toml``)."""

from __future__ import annotations

from ..design import Design
from ..errors import InfeasibleError, InputError
from .engine import study_design
from .fields import hand_fields, row_design
from .rows import Rows


def row_values(p, row: int) -> tuple[dict[str, float], str]:
    """(the row's varied and computed field values, its reason: empty where it is a valid design)."""
    study = p.study
    if isinstance(row, bool) or not isinstance(row, int) or not 0 <= row < study.rows:
        raise InputError(f"--export-design: ROW must be a row of the sweep, 0 to {study.rows - 1}, got {row!r}")
    design = study_design(study)
    fields = hand_fields(design, study.hand)
    values = study.space.values(row, row + 1)
    rows = Rows(design, study.hand, fields, values, 1, study.options.points)
    return {k: float(v[0]) for k, v in rows.values().items()}, str(rows.reason[0])


def export_design(p, row: int) -> Design:
    """The design of row ``row`` of the planned sweep ``p``, validated; InfeasibleError (one line) where
    that row is not a valid design."""
    values, reason = row_values(p, row)
    if reason:
        raise InfeasibleError(f"row {row} of the sweep is not a valid design: {reason}")
    design = study_design(p.study)
    return row_design(design, p.study.hand, hand_fields(design, p.study.hand), values)


def design_file(design: Design, row: int, hand: str) -> str:
    """The text of the design file of a row: a comment line naming it, then the design."""
    return (f"# Row {row} of a pipeclamp sweep of hand {hand} (pipeclamp sweep ... --export-design {row}).\n"
            + design.to_toml())
