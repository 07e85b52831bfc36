"""Consistency check of the paper's Table 1 piston motions for a design.

Table 1 gives, per hand, an extend speed and time and a retract speed and time.
For a cycle that starts and ends at the stroke start, the extend distance
``v_e * t_e`` must equal the retract distance ``v_r * t_r`` and fit in the
stroke. The printed values are rounded (speeds to 0.01 mm/s, times to 0.01 s),
so a difference is only significant beyond what that rounding allows:
``|dv| * t + v * |dt|`` with dv = 0.005 mm/s and dt = 0.005 s for each motion.

The check also compares the flows the two speeds imply, ``v_e * A_bore`` and
``v_r * A_annulus``: one constant pump flow would make them equal.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

#: Half a unit in the last printed digit of Table 1: speed (m/s) and time (s).
SPEED_ROUNDING = 0.005e-3
TIME_ROUNDING = 0.005


@dataclass(frozen=True)
class Table1Check:
    """Findings for one hand (lengths in m, flows in m^3/s)."""

    hand: str
    extend_distance: float
    retract_distance: float
    stroke_length: float
    difference: float
    rounding_tolerance: float
    returns_to_start: bool
    fits_stroke: bool
    extend_flow: float
    retract_flow: float
    flow_ratio: float
    statement: str

    def as_dict(self) -> dict:
        return asdict(self)


def check_hand(hand) -> Table1Check | None:
    """Check one hand's Table 1 motion; ``None`` if the hand has none."""
    t = hand.table1
    if t is None:
        return None
    de, dr = t.extend_distance, t.retract_distance
    stroke = hand.stroke[1] - hand.stroke[0]
    tol = (
        SPEED_ROUNDING * t.extend_time
        + t.extend_speed * TIME_ROUNDING
        + SPEED_ROUNDING * t.retract_time
        + t.retract_speed * TIME_ROUNDING
    )
    diff = dr - de
    returns = abs(diff) <= tol
    fits = de <= stroke + SPEED_ROUNDING * t.extend_time + t.extend_speed * TIME_ROUNDING
    qe = t.extend_speed * hand.cylinder.bore_area
    qr = t.retract_speed * hand.cylinder.annulus_area
    mm = 1e3
    parts = [
        f"extends {de * mm:.3f} mm ({t.extend_speed * mm:.2f} mm/s x {t.extend_time:.2f} s), "
        f"retracts {dr * mm:.3f} mm ({t.retract_speed * mm:.2f} mm/s x {t.retract_time:.2f} s)"
    ]
    if returns:
        parts.append(
            f"consistent: the retraction is {abs(diff) * mm:.3f} mm {'longer' if diff > 0 else 'shorter'}, "
            f"within the {tol * mm:.3f} mm that the printed rounding allows"
        )
    elif diff < 0:
        parts.append(
            f"inconsistent: the rod stops {-diff * mm:.3f} mm ({-diff / de * 100:.1f} %) short of its start, "
            f"beyond the {tol * mm:.3f} mm that rounding allows"
        )
    else:
        parts.append(
            f"inconsistent: the rod retracts {diff * mm:.3f} mm ({diff / de * 100:.1f} %) past its start, "
            f"beyond the {tol * mm:.3f} mm that rounding allows"
        )
    parts.append(
        f"the extension {'fits' if fits else 'does not fit'} the {stroke * mm:.3f} mm stroke"
        + (f" ({(stroke - de) * mm:.3f} mm unused)" if fits and stroke - de > 1e-9 else "")
    )
    parts.append(
        f"implied flows {qe * 6e4:.3f} L/min extending, {qr * 6e4:.3f} L/min retracting (ratio {qr / qe:.4f})"
    )
    return Table1Check(
        hand.name, de, dr, stroke, diff, tol, returns, fits, qe, qr, qr / qe, "; ".join(parts) + "."
    )


def check_design(design) -> list[Table1Check]:
    """Table 1 findings for every hand of ``design`` that has a Table 1 motion."""
    return [c for c in (check_hand(h) for h in design) if c is not None]
