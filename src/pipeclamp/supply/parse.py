"""Reading the supply and hose tables of a design file (``[hydraulics.supply]``,
``[hydraulics.supplies.NAME]``, ``[hands.NAME.lines]``), checked field by field.

The design file's reader (:mod:`pipeclamp.design.parse`) passes its own helpers (``number``: a
field checked against a named range of :data:`pipeclamp.design.schema.RANGES`; ``table``;
``no_unknown``), so that every message has the one form of the design's messages and this package
does not import the design's.
"""

from __future__ import annotations

from ..errors import DesignError
from .model import LINE_DEFAULTS, SUPPLY_DEFAULTS, Accumulator, Lines, Supply

SUPPLY_KEYS = {"ideal", "max_flow", "compensator_pressure", "time_constant", "line_volume", "accumulator",
               "relief_pressure"}
ACCUMULATOR_KEYS = {"volume", "precharge_pressure", "polytropic_exponent"}
LINE_KEYS = {"length", "inner_diameter", "bulk_modulus_effective", "wall_stiffness", "fitting_loss"}


def parse_supply(t: dict, where: str, name: str, supply_pressure: float, relief_pressure: float, helpers) -> Supply:
    """One supply table ``t`` (at ``where``; ``name`` "" for the default supply)."""
    number, table, no_unknown = helpers
    no_unknown(t, SUPPLY_KEYS, where)
    ideal = t.get("ideal", False)
    if not isinstance(ideal, bool):
        raise DesignError(f"{where}.ideal: expected true or false, got {ideal!r}")
    if ideal and ("max_flow" in t or "accumulator" in t):
        raise DesignError(f"{where}: an ideal source has no max_flow and no accumulator; "
                          "give ideal = true or a pump's max_flow, not both")
    vals = {}
    if "max_flow" in t:
        vals["max_flow"] = number(t, "max_flow", where, "m^3/s", "flow")
    elif name and not ideal:
        raise DesignError(f"{where}: missing field 'max_flow' (m^3/s) of the named supply (or ideal = true)")
    for key, unit, kind in (("compensator_pressure", "Pa", "pressure"), ("relief_pressure", "Pa", "pressure"),
                            ("time_constant", "s", "time"), ("line_volume", "m^3", "volume")):
        if key in t:
            vals[key] = number(t, key, where, unit, kind)
    p = vals.get("compensator_pressure", supply_pressure)
    relief = vals.get("relief_pressure", relief_pressure)
    if relief <= p:
        raise DesignError(f"{where}.relief_pressure: must be > the compensator pressure {p:g} Pa, got {relief:g} Pa"
                          if "relief_pressure" in t else
                          f"{where}.compensator_pressure: must be < the relief pressure {relief:g} Pa, got {p:g} Pa")
    acc = None
    if "accumulator" in t:
        a = table(t, "accumulator", where)
        aw = f"{where}.accumulator"
        no_unknown(a, ACCUMULATOR_KEYS, aw)
        volume = number(a, "volume", aw, "m^3", "volume")
        pre = number(a, "precharge_pressure", aw, "Pa", "pressure")
        if pre >= p:
            raise DesignError(f"{aw}.precharge_pressure: must be below the supply's pressure {p:g} Pa "
                              f"(else it holds no oil), got {pre:g} Pa")
        n = number(a, "polytropic_exponent", aw, "", "polytropic") if "polytropic_exponent" in a \
            else SUPPLY_DEFAULTS["polytropic_exponent"]
        acc = Accumulator(volume, pre, n)
    return Supply(name=name, ideal=ideal, accumulator=acc, **vals)


def parse_supplies(hyd: dict, supply_pressure: float, relief_pressure: float, helpers) -> tuple[Supply, tuple]:
    """(the default supply, the named supplies) of the ``[hydraulics]`` table."""
    number, table, no_unknown = helpers
    default = Supply()
    if "supply" in hyd:
        default = parse_supply(table(hyd, "supply", "hydraulics"), "hydraulics.supply", "", supply_pressure,
                               relief_pressure, helpers)
    named = []
    for name, t in table(hyd, "supplies", "hydraulics", optional=True).items():
        if not isinstance(t, dict):
            raise DesignError(f"hydraulics.supplies.{name}: expected a table")
        named.append(parse_supply(t, f"hydraulics.supplies.{name}", name, supply_pressure, relief_pressure, helpers))
    return default, tuple(named)


def parse_lines(t: dict, where: str, helpers) -> Lines | None:
    """A hand's ``lines`` table (None where it has none)."""
    if not t:
        return None
    number, _, no_unknown = helpers
    no_unknown(t, LINE_KEYS, where)
    if "bulk_modulus_effective" in t and "wall_stiffness" in t:
        raise DesignError(f"{where}: give bulk_modulus_effective or wall_stiffness (Pa), not both")
    vals = {k: number(t, k, where, "Pa", "bulk_modulus") for k in ("bulk_modulus_effective", "wall_stiffness") if k in t}
    return Lines(number(t, "length", where, "m", "hose_length"), number(t, "inner_diameter", where, "m", "diameter"),
                 fitting_loss=number(t, "fitting_loss", where, "", "loss_coefficient") if "fitting_loss" in t
                 else LINE_DEFAULTS["fitting_loss"], **vals)


def check_hand_supply(hand_name: str, supply_name, pump_flow, named: tuple) -> None:
    """A hand's ``supply = "NAME"``: a named supply of the design, and no ``pump_flow`` of its own beside it."""
    where = f"hands.{hand_name}.supply"
    if supply_name is None:
        return
    names = [s.name for s in named]
    if not isinstance(supply_name, str) or supply_name not in names:
        known = ", ".join(names) if names else "none: declare one as [hydraulics.supplies.NAME]"
        raise DesignError(f"{where}: unknown supply {supply_name!r} (named supplies: {known})")
    if pump_flow is not None:
        raise DesignError(f"hands.{hand_name}: give pump_flow (the hand's own pump) or supply = {supply_name!r} "
                          "(a shared one), not both")
