"""The drive's parameter vector of a hand: design values and the model's fixed constants.

The generated drive functions (``<loop>_drive`` ...) take one parameter vector: the loop's
parameters and J1, m_rod (as the loop's state function), then the drive's own (the manifest
lists them with units). Most come from the design file (``[hydraulics]`` and its supply, the hand's
``cylinder``, ``valve`` and ``lines`` tables, ``pump_flow``: :func:`pipeclamp.supply.hand_supply`);
the rest are constants of the model, documented here.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..params import parameter_value
from ..supply import hand_supply

#: An open relief valve passes the valve's rated flow this fraction above its setting.
RELIEF_OVERRIDE = 0.05
#: An open anti-cavitation check valve passes the valve's rated flow at this pressure drop, Pa.
CHECK_DROP = 2.0e4
#: Stiffness of the end stops at the stroke ends, N/m (steel on steel through the cylinder's heads).
END_STOP_STIFFNESS = 1.0e9
#: Hunt-Crossley damping velocity of the end stops, m/s (an impact at this speed is nearly plastic).
END_STOP_VELOCITY = 0.1


def drive_values(hand) -> dict[str, float]:
    """The drive's own parameters of ``hand`` by name (SI units), from the design and the constants above."""
    hyd = hand.hydraulics
    if hyd is None:
        raise InputError(f"hand '{hand.name}' has no hydraulic supply (it comes from the design's [hydraulics])")
    c, v = hand.cylinder, hand.valve
    sup = hand_supply(hand)
    lines = hand.lines
    acc = sup.accumulator
    return {
        "A_bore": c.bore_area,
        "A_annulus": c.annulus_area,
        "s_min": hand.stroke[0],
        "s_max": hand.stroke[1],
        "V0_bore": c.dead_volume_bore,
        "V0_annulus": c.dead_volume_annulus,
        "beta": hyd.bulk_modulus,
        "p_s": sup.pressure,
        "p_t": hyd.return_pressure,
        "p_relief": sup.relief_pressure,
        "bandwidth": v.bandwidth,
        "zeta": v.damping,
        "Q_rated": v.rated_flow,
        "dp_rated": v.rated_pressure_drop,
        "p_lam": v.laminar_pressure,
        "G_center": v.center_leakage,
        "G_leak": c.leakage,
        "F_coulomb": c.seal_coulomb,
        "F_breakaway": c.seal_breakaway,
        "v_stribeck": c.seal_stribeck_velocity,
        "b_viscous": c.seal_viscous,
        "Q_pump": 0.0 if sup.ideal else sup.max_flow,
        "V_supply": sup.line_volume,
        "G_relief": v.rated_flow / (RELIEF_OVERRIDE * sup.relief_pressure),
        "G_check": v.rated_flow / CHECK_DROP,
        "k_stop": END_STOP_STIFFNESS,
        "v_stop": END_STOP_VELOCITY,
        "tau_pump": sup.time_constant,
        "V_acc": 0.0 if acc is None else acc.volume,
        "p_precharge": 0.0 if acc is None else acc.precharge_pressure,
        "n_poly": 1.4 if acc is None else acc.polytropic_exponent,
        "V_line": 0.0 if lines is None else lines.volume,
        "beta_line": hyd.bulk_modulus if lines is None else lines.bulk_modulus(hyd.bulk_modulus),
        "R_line": 0.0 if lines is None else lines.laminar_resistance(hyd.oil_viscosity),
        "k_line": 0.0 if lines is None else lines.turbulent_resistance(hyd.oil_density),
    }


#: The sources of a drive function's parameters (see :func:`pipeclamp.params.parameter_keys`).
DRIVE_SOURCES = ("geometry", "hand", "drive")


def drive_parameter_vector(hand, keys) -> np.ndarray:
    """The values of the parameters ``keys`` ((source, name), a drive function's order) for ``hand``."""
    own = drive_values(hand)
    return np.array([own[name] if source == "drive" else parameter_value(hand, (source, name)) for source, name in keys],
                    dtype=float)
