"""The hydraulic supply and the hoses of a design: what they are, their defaults, and how a hand's
drive reads them (issue 22).

* :class:`Supply`: a pressure-compensated pump (largest flow ``max_flow`` m^3/s, compensator
  setting ``compensator_pressure`` Pa, first-order response ``time_constant`` s) into a supply line
  of ``line_volume`` m^3, an optional gas :class:`Accumulator`, or an ideal source (``ideal``);
* :class:`Lines`: the hose between the valve and each chamber of a hand's cylinder (``length`` m,
  ``inner_diameter`` m, its effective bulk modulus or wall stiffness Pa, the fittings' loss);
* :func:`hand_supply`: the supply that feeds one hand (:class:`HandSupply`): the hand's own pump by
  default, a named (shared) supply where the hand says ``supply = "NAME"``.

Every model reads the supply through :func:`hand_supply`: the rigid optimizer's default speed
limit, ``--model hydraulic``, ``--drive valve`` and the FMU, so that with a pump the speed is
limited by its flow everywhere and with an ideal source nowhere (the valve then limits it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

#: Defaults of the supply's and the hoses' fields, with the reasoning.
SUPPLY_DEFAULTS = {
    # the compensator of a variable-displacement piston pump strokes on in 30-100 ms (on-stroke times
    # of catalogue pumps of 10-30 cm^3/rev); a first-order lag of 50 ms stands for it
    "time_constant": 0.05,
    # a few metres of pressure hose of DN 10-12 between the pump and the valve block: 0.5 L
    "line_volume": 5.0e-4,
    # the gas of a bladder accumulator charged quickly: between isothermal (1) and adiabatic (1.4)
    "polytropic_exponent": 1.4,
}
LINE_DEFAULTS = {
    # the loss coefficient of a hose's two end fittings and a bend (entry, exit, bend: about 0.5 each)
    "fitting_loss": 1.5,
}
#: Dynamic viscosity of ISO VG 46 mineral oil at 40 C, Pa*s (46 mm^2/s times 870 kg/m^3).
OIL_VISCOSITY = 0.040


@dataclass(frozen=True)
class Accumulator:
    """A gas (bladder or piston) accumulator on the supply line: gas ``volume`` (m^3) at its
    ``precharge_pressure`` (Pa), polytropic exponent ``polytropic_exponent`` (1)."""

    volume: float
    precharge_pressure: float
    polytropic_exponent: float = SUPPLY_DEFAULTS["polytropic_exponent"]

    def capacitance(self, p: float) -> float:
        """dV_oil/dp (m^3/Pa) at the pressure ``p``: V_gas / (n p) above the precharge, else 0."""
        if p <= self.precharge_pressure:
            return 0.0
        n = self.polytropic_exponent
        return self.volume * (self.precharge_pressure / p) ** (1.0 / n) / (n * p)


@dataclass(frozen=True)
class Supply:
    """A hydraulic supply: ``ideal`` (a source at ``compensator_pressure`` of any flow), or a
    pressure-compensated pump of ``max_flow`` (m^3/s; None: each hand's own ``pump_flow``, else the
    flow its Table 1 extend speed implies) with a first-order ``time_constant`` (s) into a supply line
    of ``line_volume`` (m^3) and an optional ``accumulator``. ``compensator_pressure`` (Pa; None: the
    design's ``supply_pressure``); ``relief_pressure`` (Pa; None: the design's). ``name``: "" for the
    design's default supply (``[hydraulics.supply]``, one per hand), else the named supply's."""

    name: str = ""
    ideal: bool = False
    max_flow: float | None = None
    compensator_pressure: float | None = None
    time_constant: float = SUPPLY_DEFAULTS["time_constant"]
    line_volume: float = SUPPLY_DEFAULTS["line_volume"]
    accumulator: Accumulator | None = None
    relief_pressure: float | None = None

    def to_table(self) -> dict:
        t: dict = {}
        if self.ideal:
            t["ideal"] = True
        for k in ("max_flow", "compensator_pressure", "relief_pressure"):
            if getattr(self, k) is not None:
                t[k] = getattr(self, k)
        if not self.ideal:
            t["time_constant"] = self.time_constant
            t["line_volume"] = self.line_volume
        if self.accumulator is not None:
            a = self.accumulator
            t["accumulator"] = {"volume": a.volume, "precharge_pressure": a.precharge_pressure,
                                "polytropic_exponent": a.polytropic_exponent}
        return t


@dataclass(frozen=True)
class Lines:
    """The hoses between a hand's valve and its cylinder, one to each chamber, alike: ``length`` (m),
    ``inner_diameter`` (m), the hose's ``bulk_modulus_effective`` (Pa: its oil in series with its
    wall) or its wall's volumetric ``wall_stiffness`` (Pa: V dp/dV of the empty hose; the effective
    modulus then is 1 / (1/beta_oil + 1/wall_stiffness)); ``fitting_loss`` (1): the loss coefficient
    of its fittings. Neither modulus given: a rigid tube (the oil's bulk modulus)."""

    length: float
    inner_diameter: float
    bulk_modulus_effective: float | None = None
    wall_stiffness: float | None = None
    fitting_loss: float = LINE_DEFAULTS["fitting_loss"]

    @property
    def area(self) -> float:
        """Flow area, m^2."""
        return math.pi / 4.0 * self.inner_diameter**2

    @property
    def volume(self) -> float:
        """Oil volume of one hose, m^3."""
        return self.area * self.length

    def bulk_modulus(self, oil_bulk_modulus: float) -> float:
        """The hose's effective bulk modulus, Pa."""
        if self.bulk_modulus_effective is not None:
            return self.bulk_modulus_effective
        if self.wall_stiffness is not None:
            return 1.0 / (1.0 / oil_bulk_modulus + 1.0 / self.wall_stiffness)
        return oil_bulk_modulus

    def laminar_resistance(self, viscosity: float) -> float:
        """Hagen-Poiseuille: dp = 128 mu L Q / (pi d^4), Pa*s/m^3."""
        return 128.0 * viscosity * self.length / (math.pi * self.inner_diameter**4)

    def turbulent_resistance(self, density: float) -> float:
        """The fittings: dp = xi rho Q^2 / (2 A^2), Pa*s^2/m^6."""
        return self.fitting_loss * density / (2.0 * self.area**2)

    def to_table(self) -> dict:
        t = {"length": self.length, "inner_diameter": self.inner_diameter}
        for k in ("bulk_modulus_effective", "wall_stiffness"):
            if getattr(self, k) is not None:
                t[k] = getattr(self, k)
        t["fitting_loss"] = self.fitting_loss
        return t


@dataclass(frozen=True)
class HandSupply:
    """The supply that feeds one hand, resolved: ``kind`` "pump" or "ideal"; ``max_flow`` (m^3/s,
    None for an ideal source) and where it comes from (``flow_source``: "pump_flow", "supply",
    "table1"); the pressures (Pa), the pump's ``time_constant`` (s), ``line_volume`` (m^3), the
    ``accumulator``; ``name`` the named supply or "" (the hand's own); ``shared_with``: the other
    hands on the same named supply."""

    kind: str
    max_flow: float | None
    flow_source: str
    pressure: float
    relief_pressure: float
    time_constant: float
    line_volume: float
    accumulator: Accumulator | None
    name: str = ""
    shared_with: tuple[str, ...] = ()

    @property
    def ideal(self) -> bool:
        return self.kind == "ideal"

    def as_dict(self) -> dict:
        """JSON-ready, unit-suffixed."""
        d = {"kind": self.kind, "name": self.name or None, "max_flow_m3_per_s": self.max_flow,
             "flow_source": self.flow_source, "pressure_Pa": self.pressure, "relief_pressure_Pa": self.relief_pressure,
             "shared_with": list(self.shared_with)}
        if not self.ideal:
            d["time_constant_s"] = self.time_constant
            d["line_volume_m3"] = self.line_volume
            d["accumulator_volume_m3"] = None if self.accumulator is None else self.accumulator.volume
        return d


def pressure_source(hand) -> str:
    """Where :attr:`HandSupply.pressure` of ``hand`` comes from: ``"compensator_pressure"`` (its
    supply's own setting) or ``"supply_pressure"`` (the design's ``hydraulics.supply_pressure``)."""
    hyd = hand.hydraulics
    named = getattr(hand, "supply", None)
    sup = hyd.named_supply(named) if named else hyd.default_supply
    return "compensator_pressure" if sup.compensator_pressure is not None else "supply_pressure"


def hand_supply(hand, design_hands=None) -> HandSupply:
    """The supply of ``hand`` (see the module docstring). ``design_hands``: the design's hands, to
    name those that share a named supply (optional)."""
    hyd = hand.hydraulics
    named = getattr(hand, "supply", None)
    sup = hyd.named_supply(named) if named else hyd.default_supply
    pressure = sup.compensator_pressure if sup.compensator_pressure is not None else hyd.supply_pressure
    relief = sup.relief_pressure if sup.relief_pressure is not None else hyd.relief_pressure
    shared = ()
    if named and design_hands is not None:
        shared = tuple(h.name for h in design_hands if h.name != hand.name and getattr(h, "supply", None) == named)
    if sup.ideal:
        return HandSupply("ideal", None, "ideal", pressure, relief, sup.time_constant, sup.line_volume, None,
                          named or "", shared)
    if not named and hand.pump_flow is not None:
        flow, source = hand.pump_flow, "pump_flow"
    elif sup.max_flow is not None:
        flow, source = sup.max_flow, "supply"
    elif hand.table1 is not None:
        flow, source = hand.table1.extend_speed * hand.cylinder.bore_area, "table1"
    else:
        return HandSupply("ideal", None, "ideal", pressure, relief, sup.time_constant, sup.line_volume, None,
                          named or "", shared)
    return HandSupply("pump", flow, source, pressure, relief, sup.time_constant, sup.line_volume, sup.accumulator,
                      named or "", shared)
