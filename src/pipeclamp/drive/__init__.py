"""The hydraulic drive of a hand: proportional valve, oil and cylinder chambers (issue 10).

The model (derived once for any loop type in ``derive/drive.py``, whose docstring states every
equation; generated into ``<loop>_drive*`` CasADi functions and the C library's
``pipeclamp_<hand>_drive_*`` API):

* a critically centred 4/3 proportional valve with second-order spool dynamics, the turbulent
  orifice law per edge turning laminar below ``valve.laminar_pressure``;
* two oil chambers whose volumes follow the rod, with the effective bulk modulus, internal
  leakage, relief and anti-cavitation valves that keep the pressures within [tank, relief];
* seal friction (Coulomb with a Stribeck rise, viscous), end stops at the stroke ends, and the
  equivalent model (Eq. 9-11) carrying the cylinder force to the arms.

* :class:`~pipeclamp.drive.plant.Plant`: one hand's generated functions with its parameters;
* :func:`simulate_valve`: forward runs under a valve command (:class:`DriveRun`);
* :func:`track`: a position controller (feedforward from the inverse model, feedback on position
  and speed) following a motion profile;
* :func:`natural_frequency`, :func:`lowest_natural_frequency`: omega_h(s).
"""

from .control import PositionController, track
from .plant import Plant
from .run import DriveRun, lowest_natural_frequency, natural_frequency, read_command_csv, simulate_valve

__all__ = ["Plant", "DriveRun", "simulate_valve", "track", "PositionController", "natural_frequency",
           "lowest_natural_frequency", "read_command_csv"]
