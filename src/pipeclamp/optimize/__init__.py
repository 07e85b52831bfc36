"""Optimal cylinder motion: minimum-time, least-energy, least-jerk and mixed moves of one hand,
and the clamping sequence.

One concept per module:

* :mod:`.limits`: the limits of a move (:class:`Limits`, :func:`default_limits` from the hydraulics);
* :mod:`.move`: the move itself (end points, moment, end speed) and the equivalent model along it;
* :mod:`.result`: :class:`OptimalMove`, and the time base of its arrays;
* :mod:`.stroke`: the minimum time posed over the stroke, by IPOPT;
* :mod:`.planner`: the same by the compiled phase-plane planner of the C library (reachability);
* :mod:`.timedomain`: the moves posed over time (energy, jerk, mix, a jerk limit);
* :mod:`.multibody`: the multibody model's minimum time over the stroke;
* :mod:`.energy`: the least energy posed over the stroke (convex);
* :mod:`.reference`: an independent reference (the phase-plane minimum time);
* :mod:`.checks`: every limit on a finer grid, the phases and their binding limits;
* :mod:`.sequence`: the clamping sequence;
* :mod:`.synchronized`: several hands' moves made to end together (time scaling);
* :mod:`.dispatch`: :func:`optimize`, which picks the problem and the method.
"""

from .checks import VIOLATION_TOLERANCE
from .dispatch import METHODS, OBJECTIVES, minimum_time, optimize
from .limits import Limits, default_limits, limits_with
from .move import check_moment, moment_values
from .reference import phase_plane_minimum_time
from .result import TIME_BASE, OptimalMove
from .sequence import SequenceResult, sequence
from .synchronized import SynchronizedMoves, synchronized, time_scaled
from .timedomain import time_domain

__all__ = [
    "Limits", "default_limits", "limits_with", "OptimalMove", "TIME_BASE", "optimize", "minimum_time", "time_domain",
    "sequence", "SequenceResult", "synchronized", "SynchronizedMoves", "time_scaled", "phase_plane_minimum_time",
    "check_moment", "moment_values", "VIOLATION_TOLERANCE", "OBJECTIVES", "METHODS",
]
