"""A pump supply that several hands share (``supply = "NAME"`` in each), as one state in a run
where they move together (issue 22): its pressure ``p_supply`` and its pump's flow ``q_pump``,
integrated once, with every hand's valve at that one pressure.

Each hand's drive (the generated ``<loop>_drive``) carries a supply of its own in its state; a hand
on a shared supply has its state's ``p_supply`` and ``q_pump`` replaced by the shared ones before
its right-hand side is evaluated (their own rates are then not used), and the shared state follows
the generated ``<loop>_supply`` (the same equations as the drive's own supply,
:func:`pipeclamp_derive.drive.supply_node`) with the valves' flow the sum of the hands' P-port
flows (the drive's output ``q_supply``):

    C(p) p' = q_pump - sum_k q_supply,k - q_relief(p) - q_bleed(p),  q_pump' = (Q_demand(p) - q_pump) / tau.

The supply's parameters are the named supply's (every hand on it reads the same: pump, line,
accumulator, pressures); the relief valve at its port is that of the largest valve it feeds (its
conductance the largest of the hands', :data:`pipeclamp.drive.parameters.RELIEF_OVERRIDE`). A hand
on a supply of its own, or on an ideal source, keeps its drive as it is.

The volume balance of a run: pump delivery + the oil the supply node gave up (its line's
compression and the accumulator's discharge, ``stored_volume``, closed forms) = the valves' inflow
+ the bleed + the relief, each integrated with the run (:func:`volume_balance`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .model import hand_supply

#: The drive state's places of the supply (``pipeclamp.drive.plant.STATE``).
P_SUPPLY, Q_PUMP = 4, 7
#: The names of the integrated flows of a shared supply, in order (m^3).
INTEGRALS = ("pump_delivery", "valve_inflow", "bleed", "relief")


@dataclass
class SharedSupply:
    """One pump supply several hands share: ``name``, the ``hands`` (names, in the run's order),
    its generated function ``function``, its parameter vector ``params``, the compensator's setting
    ``pressure`` (Pa), the pump's ``max_flow`` (m^3/s) and ``time_constant`` (s), the ``relief`` (Pa)."""

    name: str
    hands: tuple[str, ...]
    function: object
    params: np.ndarray
    pressure: float
    max_flow: float
    time_constant: float
    relief: float

    def initial_state(self, q_valves=None) -> np.ndarray:
        """(p_supply Pa, q_pump m^3/s) at rest, as each hand's own supply starts
        (:func:`pipeclamp.supply.rest.rest_supply`): the pump delivering the bleed and what the valves
        draw at rest, ``q_valves(p)`` (m^3/s at the supply pressure p: the hands' leakage; None: nothing)."""
        from .rest import rest_supply

        def rates(p, q):
            r = self.terms([p, q], 0.0 if q_valves is None else float(q_valves(p)))
            return float(r["d_p_supply"]), float(r["d_q_pump"])

        return np.array(rest_supply(rates, self.pressure, self.time_constant, self.relief))

    def terms(self, x, q_valves) -> dict:
        """The supply's rates and flows at the state ``x`` = (p_supply, q_pump) with the valves drawing
        ``q_valves`` (m^3/s): CasADi values (or symbols) by the generated function's output names."""
        import casadi as ca

        return self.function(p_supply=x[0], q_pump=x[1], q_valves=q_valves, params=ca.DM(self.params))


def shared_supplies(hands) -> list[SharedSupply]:
    """The pump supplies that two or more of ``hands`` (Hand objects) share, in the order of their first
    hand. A named supply of one hand here, or an ideal one, is not shared (each hand keeps its own)."""
    from ..drive.parameters import drive_values
    from ..functions import drive_functions

    groups: dict = {}
    for h in hands:
        name = getattr(h, "supply", None)
        if name and not hand_supply(h).ideal:
            groups.setdefault(name, []).append(h)
    out = []
    for name, hs in groups.items():
        if len(hs) < 2:
            continue
        fns = drive_functions(hs[0].loop)
        if fns.supply is None:
            raise InputError(f"supply '{name}': the generated drive has no supply function: regenerate "
                             "(`pipeclamp derive`)")
        vals = [drive_values(h) for h in hs]
        own = dict(vals[0])
        own["G_relief"] = max(v["G_relief"] for v in vals)
        for (_, key) in fns.supply_params:
            if key != "G_relief" and any(v[key] != own[key] for v in vals[1:]):  # the design's one supply: never
                raise InputError(f"supply '{name}': its hands read different values of {key}")
        params = np.array([own[key] for _, key in fns.supply_params], dtype=float)
        out.append(SharedSupply(name, tuple(h.name for h in hs), fns.supply, params, own["p_s"], own["Q_pump"],
                                own["tau_pump"], own["p_relief"]))
    return out


def volume_balance(supply: SharedSupply, p_supply: np.ndarray, integrals: np.ndarray) -> dict:
    """The supply's volume account over a run (m^3): ``integrals`` (n, 4) the running integrals of
    :data:`INTEGRALS`, ``p_supply`` (n) its pressure. The node's discharge is its stored oil at the
    start less at the end (closed forms of the supply function's ``stored_volume``)."""
    stored = np.asarray(supply.function(p_supply=p_supply.reshape(1, -1), q_pump=0, q_valves=0,
                                        params=supply.params)["stored_volume"]).ravel()
    discharge = stored[0] - stored
    delivered, inflow, bleed, relief = (integrals[:, k] for k in range(4))
    residual = delivered + discharge - inflow - bleed - relief
    return {"pump_delivery_m3": float(delivered[-1]), "node_discharge_m3": float(discharge[-1]),
            "valve_inflow_m3": float(inflow[-1]), "bleed_m3": float(bleed[-1]), "relief_m3": float(relief[-1]),
            "residual_m3": float(residual[-1]), "largest_residual_m3": float(np.max(np.abs(residual)))}
