"""A pump supply's steady state at rest: the pressure and the pump's flow at which both stay as they
are while the valves draw what they draw at rest (their leakage), so that a run starts without the
dip of a pump that first has to stroke on.

The supply's equations (:func:`pipeclamp_derive.drive.supply_node`):
``C(p) p' = q_pump - q_valves(p) - q_relief(p) - q_bleed(p)`` and ``q_pump' = (Q_demand(p) - q_pump) / tau``.
At rest ``q_pump = Q_demand(p)`` and ``p`` is the root of ``Q_demand(p) - q_valves(p) - q_relief(p) -
q_bleed(p)`` (decreasing in p: the pump asks for less and the outflows grow as p rises). With no flow
drawn it is ``p_s (1 - droop b / (1 + b))``, where the compensator's bleed b balances its demand.
"""

from __future__ import annotations

import math

from ..errors import InputError


def rest_supply(rates, pressure: float, time_constant: float, relief: float) -> tuple[float, float]:
    """(p_supply Pa, q_pump m^3/s) at rest. ``rates(p, q)``: the supply's (dp/dt Pa/s, dq_pump/dt
    (m^3/s)/s) at the pressure p with the pump delivering q (the rest of the state as it starts);
    ``pressure``: the compensator's setting p_s, Pa; ``time_constant``: the pump's tau, s;
    ``relief``: the relief pressure, Pa (the root is sought within [0, 2 relief])."""
    from scipy.optimize import brentq

    def demand(p):  # Q_demand(p): the pump's rate from q = 0, times tau
        return time_constant * float(rates(p, 0.0)[1])

    def net(p):  # the sign of the node's net inflow with the pump at its demand
        return float(rates(p, demand(p))[0])

    lo, hi = 0.5 * pressure, pressure
    if net(hi) > 0:  # the valves give oil back above the setting (chambers above it): up to the relief
        lo, hi = hi, 2.0 * max(relief, pressure)
    elif net(lo) < 0:  # they draw more than the pump gives at its full flow
        lo = 0.0
    if not (net(lo) >= 0 >= net(hi)) or not all(math.isfinite(net(p)) for p in (lo, hi)):
        raise InputError(f"supply: no pressure within [{lo:g}, {hi:g}] Pa at which the pump holds the supply at rest")
    p = brentq(net, lo, hi, xtol=1e-6, rtol=4 * 2.0**-52)
    return float(p), demand(p)
