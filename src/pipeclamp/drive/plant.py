"""The drive plant of one hand: its generated functions, parameters, initial state and integrators.

The state x (10, SI units) and the right-hand side are those of the generated ``<loop>_drive``
function (derived in ``derive/drive.py``; its manifest entry documents every element):
``s, sdot, spool, spool_rate, p_supply, p_bore, p_annulus, q_pump, p_line_bore, p_line_annulus``. The integrators here add, as extra
states, the integrals of the bookkeeping outputs (energies, J; volumes, m^3), so that the energy
and volume balances hold to the integrator's tolerance. Integration is CasADi's CVODES (BDF, a
dense Newton matrix from the derivative of the generated right-hand side, which is the generated
Jacobian ``<loop>_drive_jacobian``), on states scaled to order one.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np

from ..errors import InputError
from ..functions import drive_functions
from ..integration import OPTIONS as INTEGRATOR_OPTIONS
from ..numeric import real_array
from .parameters import drive_parameter_vector

#: The state vector's names (the generated function's order).
STATE = ("s", "sdot", "spool", "spool_rate", "p_supply", "p_bore", "p_annulus", "q_pump", "p_line_bore",
         "p_line_annulus")
#: Bookkeeping outputs integrated as extra states, and the names of their integrals.
INTEGRALS = {
    "power_supply": "supply_energy",
    "power_throttling": "throttling_loss",
    "power_piston": "piston_work",
    "power_seal": "seal_friction_loss",
    "power_compression": "compression_energy",
    "power_stop": "stop_work",
    "power_moment": "moment_work",
    "q_bore": "volume_bore",
    "q_annulus": "volume_annulus",
    "qc_bore": "compression_volume_bore",
    "qc_annulus": "compression_volume_annulus",
}
#: Newton iterations per stage of the fixed-step implicit method.
NEWTON_ITERATIONS = 4
#: Tolerances of CVODES on the scaled states.
RTOL, ATOL = 1e-10, 1e-11
#: Most steps of CVODES between two output times (the work of a run is bounded by this times the
#: output steps, see :func:`pipeclamp.drive.run.check_run_grid`).
MAX_STEPS_BETWEEN_OUTPUTS = 200_000


class Plant:
    """One hand's drive: ``rhs``, ``jacobian``, ``omega_h`` and ``feedforward`` with the hand's parameters.

    ``tilt_deg``: the deck's heel, deg (:mod:`pipeclamp.gravity`): the links' weight joins the
    moment on the arms as ``M_g(s) = -Q_g(s) / (claws * dphi1/ds)`` (kinematics at s clipped onto
    the stroke), so that its generalized force on s is exactly Q_g; every method here (and the
    integrators) adds it to the moment given, and the integral ``moment_work`` then holds the links'
    work too. 0 (level) leaves every function as it is."""

    def __init__(self, hand, tilt_deg: float = 0.0):
        from ..gravity import check_no_dead_point, check_tilt

        self.hand = hand
        self.tilt_deg = check_tilt(tilt_deg)
        self._gravity = None
        if self.tilt_deg:
            from ..gravity import casadi_gravity_moment

            check_no_dead_point(hand)
            sym = ca.MX.sym("s")
            m = casadi_gravity_moment(hand, ca.fmin(ca.fmax(sym, hand.stroke[0]), hand.stroke[1]), self.tilt_deg)
            self._gravity = ca.Function("gravity_moment", [sym], [m, ca.jacobian(m, sym)], ["s"],
                                        ["moment", "dmoment_ds"])
        self.functions = drive_functions(hand.loop)
        self.keys = self.functions.params
        self.params = drive_parameter_vector(hand, self.keys)
        self.aux_names = tuple(a["name"] for a in self.functions.entry["aux"])
        self._p = ca.DM(self.params)
        v = {name: val for (source, name), val in zip(self.keys, self.params) if source == "drive"}
        self.values = v
        length = hand.stroke[1] - hand.stroke[0]
        v_ref = v["Q_rated"] / v["A_bore"]
        q_ref = v["Q_pump"] if v["Q_pump"] > 0 else v["Q_rated"]
        self.state_scale = np.array([length, v_ref, 1.0, 2 * math.pi * v["bandwidth"], v["p_s"], v["p_s"], v["p_s"],
                                     q_ref, v["p_s"], v["p_s"]])
        energy = self.energy_scale = v["p_s"] * v["A_bore"] * length
        volume = v["A_bore"] * length
        self.integral_scale = np.array([energy if k.startswith("power") else volume for k in INTEGRALS])
        self._integrators: dict = {}

    # ---- the links' weight under a heel -------------------------------------------------
    def gravity_moment(self, s):
        """The links' weight as a moment on each arm, N*m (numpy, any shape of s; CasADi for a
        symbolic s); 0 on a level deck."""
        if self._gravity is None:
            return 0.0 * s if isinstance(s, (ca.MX, ca.SX)) else np.zeros(np.shape(s))
        if isinstance(s, (ca.MX, ca.SX)):
            return self._gravity(s)[0]
        a = np.asarray(s, dtype=float)
        return np.asarray(self._gravity.map(max(a.size, 1))(a.reshape(1, -1))[0]).reshape(a.shape)

    def total_moment(self, s, moment):
        """The moment given (N*m per arm) plus the links' weight's at s (exactly ``moment`` when level)."""
        return moment if self._gravity is None else moment + self.gravity_moment(s)

    # ---- the generated functions with this hand's parameters -----------------------------
    def rhs(self, x, u: float, moment: float = 0.0) -> dict:
        """dx/dt (``xdot``) and the bookkeeping outputs at one state, as numpy values."""
        moment = self.total_moment(float(np.asarray(x, dtype=float)[0]), moment)
        res = self.functions.rhs(x=ca.DM(x), u=u, moment=moment, params=self._p)
        return {k: (np.asarray(val).ravel() if k == "xdot" else float(val)) for k, val in res.items()}

    def outputs(self, X: np.ndarray, U: np.ndarray, moment) -> dict[str, np.ndarray]:
        """The bookkeeping outputs along a trajectory: X (n, 10), U (n,), moment (N*m per arm: a number, or n values)."""
        n = X.shape[0]
        f = self.functions.rhs.map(n)
        m = np.broadcast_to(np.asarray(moment, dtype=float), (n,))
        m = np.asarray(self.total_moment(X[:, 0], m), dtype=float).reshape(1, n)
        res = f(x=X.T, u=np.asarray(U).reshape(1, n), moment=m, params=ca.repmat(self._p, 1, n))
        return {k: np.asarray(val) if k == "xdot" else np.asarray(val).ravel() for k, val in res.items()}

    def jacobian(self, x, u: float, moment: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """(d xdot / d x (10x10), d xdot / d (u, moment) (10x2)) at one state."""
        s = float(np.asarray(x, dtype=float)[0])
        res = self.functions.jacobian(x=ca.DM(x), u=u, moment=self.total_moment(s, moment), params=self._p)
        dx, din = np.asarray(res["dxdot_dx"]), np.asarray(res["dxdot_din"])
        if self._gravity is not None:  # the weight's moment changes with s
            dx = dx.copy()
            dx[:, 0] += din[:, 1] * float(self._gravity(s)[1])
        return dx, din

    def omega_h(self, s) -> np.ndarray:
        """omega_h(s), rad/s (arrays of any shape)."""
        s = real_array(s, "s", "m")
        out = self.functions.omega_h(s=s.reshape(1, -1), params=self._p)
        return np.asarray(out["omega_h"]).reshape(s.shape)

    def feedforward(self, s, sdot, sddot, moment=0.0) -> dict[str, np.ndarray]:
        """The inverse model (valve command u, force N, load pressure Pa, bore flow m^3/s) for a motion."""
        arrays = [real_array(a, k, unit) for a, k, unit in ((s, "s", "m"), (sdot, "sdot", "m/s"),
                                                            (sddot, "sddot", "m/s^2"), (moment, "moment", "N*m"))]
        try:
            arrays = np.broadcast_arrays(*arrays)
        except ValueError:
            raise InputError(f"s, sdot, sddot, moment: shapes {[a.shape for a in arrays]} do not broadcast") from None
        shape = arrays[0].shape
        if self._gravity is not None:
            arrays = (*arrays[:3], np.asarray(self.total_moment(arrays[0], arrays[3]), dtype=float))
        rows = {k: a.reshape(1, -1) for k, a in zip(("s", "sdot", "sddot", "moment"), arrays)}
        n = rows["s"].shape[1]
        res = self.functions.feedforward.map(max(n, 1))(params=ca.repmat(self._p, 1, max(n, 1)), **rows)
        return {k: np.asarray(v).reshape(shape) for k, v in res.items()}

    # ---- states ------------------------------------------------------------------------
    def hold_pressures(self, s0: float, moment: float = 0.0) -> tuple[float, float]:
        """Chamber pressures (Pa) that hold the rod at rest at ``s0`` under ``moment``, the lower at tank.

        At a stroke end the stop takes a load that pushes the rod onto it.
        """
        v = self.values
        # the force that holds the rod: minus m_eq times its acceleration without pressure (as the C API)
        r = self.rhs([s0, 0.0, 0.0, 0.0, v["p_s"], 0.0, 0.0, 0.0, 0.0, 0.0], 0.0, moment)
        f = -r["m_eq"] * r["xdot"][1]
        s_min, s_max = self.hand.stroke
        if s0 <= s_min:
            f = min(f, 0.0)
        elif s0 >= s_max:
            f = max(f, 0.0)
        p_t, A_b, A_a = v["p_t"], v["A_bore"], v["A_annulus"]
        if f >= p_t * (A_b - A_a):
            p_b, p_a = (f + p_t * A_a) / A_b, p_t
        else:
            p_b, p_a = p_t, (p_t * A_b - f) / A_a
        return min(p_b, v["p_relief"]), min(p_a, v["p_relief"])

    def initial_state(self, s0: float | None = None, moment: float = 0.0) -> np.ndarray:
        """At rest at ``s0`` (default the stroke start), spool centred, the chambers (and their hoses)
        at the pressures that hold the load (:meth:`hold_pressures`) and the supply at its own rest
        there (:meth:`rest_supply`): a pump's pressure and flow then stay as they are (an ideal source:
        p_s, no flow)."""
        s0 = self.hand.stroke[0] if s0 is None else float(s0)
        p_b, p_a = self.hold_pressures(s0, moment)
        x = np.array([s0, 0.0, 0.0, 0.0, self.values["p_s"], p_b, p_a, 0.0, p_b, p_a])
        x[4], x[7] = self.rest_supply(x, moment)
        return x

    def rest_supply(self, x, moment: float = 0.0) -> tuple[float, float]:
        """(p_supply Pa, q_pump m^3/s) at which the hand's own pump supply stays at rest with the rest
        of the state ``x`` as it is and the valve as ``x`` has it (u = 0): the pump delivers the
        compensator's bleed and the valve's leakage (:func:`pipeclamp.supply.rest.rest_supply`).
        An ideal source (``Q_pump`` 0): (p_s, 0)."""
        v = self.values
        if v["Q_pump"] <= 0:
            return v["p_s"], 0.0
        from ..supply.rest import rest_supply

        y = np.array(x, dtype=float)

        def rates(p, q):
            y[4], y[7] = p, q
            xdot = self.rhs(y, 0.0, moment)["xdot"]
            return xdot[4], xdot[7]

        return rest_supply(rates, v["p_s"], v["tau_pump"], v["p_relief"])

    def dead_head_pressure(self, s: float | None = None) -> float:
        """The supply pressure (Pa) at which the hand's pump holds it dead-headed: the valve fully open
        to extend (spool at +1), the rod stopped at ``s`` (default the stroke's end), the bore and its
        hose at the supply's pressure and the annulus and its hose at the tank's, so that no oil flows
        to the cylinder; the pump then delivers the compensator's bleed and the valve's leakage, its
        supply at rest (:func:`pipeclamp.supply.rest.rest_supply`): the compensator's setting p_s less
        its droop, p_s (1 - droop b / (1 + b)) without leakage. An ideal source: p_s."""
        v = self.values
        if v["Q_pump"] <= 0:
            return float(v["p_s"])
        from ..supply.rest import rest_supply

        s = self.hand.stroke[1] if s is None else float(s)
        p_t = v["p_t"]
        y = np.array([s, 0.0, 1.0, 0.0, v["p_s"], v["p_s"], p_t, 0.0, v["p_s"], p_t], dtype=float)

        def rates(p, q):
            y[4] = y[5] = y[8] = p
            y[7] = q
            xdot = self.rhs(y, 1.0)["xdot"]
            return xdot[4], xdot[7]

        return rest_supply(rates, v["p_s"], v["tau_pump"], v["p_relief"])[0]

    # ---- integration -------------------------------------------------------------------
    def _dae(self, command, contact=None):
        """The scaled, augmented DAE; ``command`` is None (u a parameter) or a CasADi Function of t.

        With a ``contact`` (:class:`pipeclamp.contact.dynamics.ContactModel`) the claws press on the
        pipe: its moment on each arm (Eq. 9's M) joins the given moment, and one more state
        integrates the contact's loss (J), after the integrals."""
        nx, ni = len(STATE), len(INTEGRALS)
        z = ca.MX.sym("z", nx + ni + (contact is not None))
        t = ca.MX.sym("t")
        p = ca.MX.sym("p", 2)  # u (used without a command function), moment
        xs = ca.DM(self.state_scale)
        u = p[0] if command is None else command(t)
        x = z[:nx] * xs
        moment, extra = self.total_moment(x[0], p[1]), []
        if contact is not None:
            ct = contact.terms(x[0], x[1])
            moment = moment + ct["moment"]
            extra = [ct["loss_rate"] / self.energy_scale]
        res = self.functions.rhs(x=x, u=u, moment=moment, params=self._p)
        rates = ca.vertcat(*[res[k] for k in INTEGRALS]) / ca.DM(self.integral_scale)
        return {"x": z, "t": t, "p": p, "ode": ca.vertcat(res["xdot"] / xs, rates, *extra)}

    def integrator(self, tf, command=None, key=None, contact=None, budget=None):
        """CVODES from t = 0 to the times ``tf`` (a float, or an increasing array: the output grid);
        with a ``contact`` the claws press on a pipe (see :meth:`_dae`); a ``budget``
        (:class:`pipeclamp.integration.EvaluationBudget`) stops it after that many evaluations."""
        opts = {"reltol": RTOL, "abstol": ATOL, "max_num_steps": MAX_STEPS_BETWEEN_OUTPUTS, **INTEGRATOR_OPTIONS}
        if contact is not None:  # a stiff, lightly damped contact: BDF of order <= 2 (A-stable)
            opts["max_multistep_order"] = 2
        grid = np.atleast_1d(np.asarray(tf, dtype=float))
        ck = None if key is None or contact is not None or budget is not None else (key, tuple(grid.tolist()))
        if ck is not None and ck in self._integrators:
            return self._integrators[ck]
        dae = self._dae(command, contact)
        if budget is not None:  # counts each evaluation (adds 0.0 to ds/dt)
            dae["ode"] = ca.vertcat(dae["ode"][0] + budget(dae["t"]), dae["ode"][1:])
        integ = ca.integrator(f"drive_{self.hand.name}", "cvodes", dae, 0.0, grid.tolist(), opts)
        if ck is not None:
            self._integrators[ck] = integ
        return integ

    def implicit_step(self, h: float, substeps: int = 1, newton: int = NEWTON_ITERATIONS) -> ca.Function:
        """One fixed step of length ``h`` (s) in ``substeps`` substeps of the two-stage, L-stable,
        stiffly accurate SDIRK method of order 2 (Alexander 1977, gamma = 1 - 1/sqrt(2)), each stage
        solved by ``newton`` Newton iterations with the generated Jacobian: the method of the C
        library's ``pipeclamp_<hand>_drive_step``. Stiff switches inside a step (a check valve
        opening, the rod meeting an end stop) stay implicit. The integrals (:data:`INTEGRALS`) take
        the same stages.

        Function (x[10], integrals[11], u, moment) -> (x_next, integrals_next), u held over the step.
        """
        key = ("sdirk2", h, substeps, newton)
        if key in self._integrators:
            return self._integrators[key]
        nx = len(STATE)
        x = ca.SX.sym("x", nx)
        q = ca.SX.sym("integrals", len(INTEGRALS))
        u, m = ca.SX.sym("u"), ca.SX.sym("moment")
        p = ca.DM(self.params)
        f, jac = self.functions.rhs, self.functions.jacobian
        gamma = 1.0 - 1.0 / math.sqrt(2.0)
        hs = h / substeps

        grav = self._gravity

        def stage(c, guess):
            """Y = c + hs*gamma*f(Y) by Newton's method from ``guess``; (Y, f(Y), integrands at Y)."""
            y = guess
            for _ in range(newton):
                mg = m if grav is None else m + grav(y[0])[0]
                r = f(x=y, u=u, moment=mg, params=p)
                ja = jac(x=y, u=u, moment=mg, params=p)
                a = ja["dxdot_dx"]
                if grav is not None:  # the weight's moment changes with s
                    a = a + ca.mtimes(ja["dxdot_din"][:, 1] * grav(y[0])[1], ca.DM.eye(nx)[0, :])
                y = y - solve_pivoted(ca.DM.eye(nx) - hs * gamma * a, y - c - hs * gamma * r["xdot"])
            r = f(x=y, u=u, moment=m if grav is None else m + grav(y[0])[0], params=p)
            return r["xdot"], ca.vertcat(*[r[k] for k in INTEGRALS])

        # one substep as a function, called substeps times (keeps the expression graph small)
        xs, qs = ca.SX.sym("xs", nx), ca.SX.sym("qs", len(INTEGRALS))
        f1, g1 = stage(xs, xs)
        y1 = xs + hs * gamma * f1
        c2 = xs + hs * (1 - gamma) * f1
        f2, g2 = stage(c2, y1)
        sub = ca.Function("sdirk2_substep", [xs, qs, u, m],
                          [c2 + hs * gamma * f2, qs + hs * ((1 - gamma) * g1 + gamma * g2)])
        xk, qk = x, q
        for _ in range(substeps):
            xk, qk = sub(xk, qk, u, m)
        fn = ca.Function("sdirk2", [x, q, u, m], [xk, qk], ["x", "integrals", "u", "moment"], ["x_next", "integrals_next"])
        self._integrators[key] = fn
        return fn

    def pack(self, x, integrals=None) -> np.ndarray:
        """The integrator's scaled state from x (10) and the integrals (default zero)."""
        i = np.zeros(len(INTEGRALS)) if integrals is None else np.asarray(integrals, dtype=float)
        return np.concatenate([np.asarray(x, dtype=float) / self.state_scale, i / self.integral_scale])

    def unpack(self, z) -> tuple[np.ndarray, np.ndarray]:
        """(x (.., 10), integrals (.., 11)) from scaled integrator states (columns are time points)."""
        z = np.asarray(z)
        nx = len(STATE)
        if z.ndim == 1:
            return z[:nx] * self.state_scale, z[nx:] * self.integral_scale
        return (z[:nx].T * self.state_scale), (z[nx:].T * self.integral_scale)


def solve_pivoted(a, b):
    """x with a x = b (SX, dense n x n): Gaussian elimination with partial pivoting, the pivot brought up
    by compare-and-swap of rows (if_else), the operations in the order of the C library's solver."""
    n = a.shape[0]
    A = [[a[i, j] for j in range(n)] for i in range(n)]
    B = [b[i] for i in range(n)]
    for k in range(n):
        for i in range(k + 1, n):
            swap = ca.fabs(A[i][k]) > ca.fabs(A[k][k])
            for j in range(k, n):
                A[k][j], A[i][j] = ca.if_else(swap, A[i][j], A[k][j]), ca.if_else(swap, A[k][j], A[i][j])
            B[k], B[i] = ca.if_else(swap, B[i], B[k]), ca.if_else(swap, B[k], B[i])
        for i in range(k + 1, n):
            m = A[i][k] / A[k][k]
            for j in range(k + 1, n):
                A[i][j] = A[i][j] - m * A[k][j]
            B[i] = B[i] - m * B[k]
    x = [None] * n
    for k in range(n - 1, -1, -1):
        s = B[k]
        for j in range(k + 1, n):
            s = s - A[k][j] * x[j]
        x[k] = s / A[k][k]
    return ca.vertcat(*x)


def check_command(u, name: str = "--valve") -> float:
    """A valve command: a finite number in [-1, 1]."""
    if isinstance(u, bool) or not isinstance(u, (int, float)) or not math.isfinite(u) or not -1.0 <= u <= 1.0:
        raise InputError(f"{name}: the valve command must be a number in [-1, 1], got {u!r}")
    return float(u)
