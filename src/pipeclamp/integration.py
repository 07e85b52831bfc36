"""Calling CasADi's integrators (CVODES, IDAS) with bounded work and one-line failures.

A stiff or degenerate design (tiny masses against a stiff contact, a state that leaves the region
where the model is defined) makes an integrator fail in one of a few ways: a right-hand side that
is not finite (CasADi prints a warning per evaluation and CVODES retries with ever smaller steps,
for minutes), too many steps between two output times, or steps that do not converge. Here:

* :data:`OPTIONS` make a right-hand side that is not finite an immediate failure
  (``regularity_check``) and silence CasADi's and SUNDIALS' own messages;
* :func:`guarded` wraps an integrator so that a failure, or a result that is not finite, raises
  :class:`~pipeclamp.errors.InputError` with one line: what failed, the user-level reason, and
  what to change. The text CasADi writes on standard error during the call is taken in (from the
  calling thread only: a progress line of another thread passes) and shown only when the call
  succeeds.
"""

from __future__ import annotations

import contextlib
import re
import sys
import threading

import casadi as ca
import numpy as np

from .errors import InputError

#: Options every integrator of pipeclamp takes (see the module docstring).
OPTIONS = {"regularity_check": True, "show_eval_warnings": False, "disable_internal_warnings": True}

#: SUNDIALS' return flags and what they mean for the user.
_REASONS = {
    "TOO_MUCH_WORK": "it needed more steps than allowed between two output times (the dynamics are far faster "
                     "than the output step)",
    "CONV_FAILURE": "its Newton iterations did not converge (the design is too stiff for the numbers)",
    "ERR_FAILURE": "its error test failed repeatedly (the design is too stiff for the numbers)",
    "TOO_MUCH_ACC": "the accuracy asked for is beyond double precision for these numbers",
    "RHSFUNC_FAIL": "the model's rates stopped being finite numbers",
    "FIRST_RHSFUNC_ERR": "the model's rates are not finite numbers at the start",
    "REPTD_RHSFUNC_ERR": "the model's rates stopped being finite numbers",
    "UNREC_RHSFUNC_ERR": "the model's rates stopped being finite numbers",
    "RES_FAIL": "the model's residual stopped being finite",
    "REP_RES_ERR": "the model's residual stopped being finite",
    "LINIT_FAIL": "its linear solver could not start",
    "LSETUP_FAIL": "its Newton matrix is singular (a degenerate design)",
    "LSOLVE_FAIL": "its Newton matrix is singular (a degenerate design)",
    "ILL_INPUT": "the inputs are out of the range the integrator takes",
}

#: The advice of a drive's or a forward run's failure (what to change).
DESIGN_ADVICE = ("check the design's masses and inertias (m1, m2, m_rod, J1, J2), the bore and the contact's "
                 "stiffness and damping for physically sensible values, or shorten the run")


class EvaluationBudget(ca.Callback):
    """A CasADi function of t that returns 0.0 and counts its evaluations; past ``limit`` it fails,
    which stops the integrator whose right-hand side adds it (``spent`` then True, ``t`` where)."""

    def __init__(self, limit: int):
        ca.Callback.__init__(self)
        self.limit, self.count, self.spent, self.t = int(limit), 0, False, float("nan")
        self.construct("evaluation_budget", {"enable_fd": False})

    def get_n_in(self):
        return 1

    def get_n_out(self):
        return 1

    def eval(self, arg):
        self.count += 1
        if self.count > self.limit:
            self.spent, self.t = True, float(arg[0])
            raise RuntimeError("pipeclamp: the evaluation budget is spent")
        return [0.0]


class _ThreadFilter:
    """A stand-in for ``sys.stderr`` that keeps what one thread writes and passes the rest on."""

    def __init__(self, target, thread):
        self._target, self._thread, self.kept = target, thread, []

    def write(self, text):
        if threading.current_thread() is self._thread:
            self.kept.append(text)
            return len(text)
        return self._target.write(text)

    def flush(self):
        if threading.current_thread() is not self._thread:
            self._target.flush()

    def __getattr__(self, name):
        return getattr(self._target, name)


@contextlib.contextmanager
def _captured():
    f = _ThreadFilter(sys.stderr, threading.current_thread())
    with contextlib.redirect_stderr(f):
        yield f


def failure_reason(text: str) -> str:
    """The user-level reason in CasADi's or SUNDIALS' message ``text``."""
    if "NaN detected" in text or "Inf detected" in text:
        return "the model's rates stopped being finite numbers (a state left the range the model carries)"
    m = re.search(r'returned "(?:CV_|IDA_)?([A-Z_]+)"', text)
    if m and m.group(1) in _REASONS:
        return _REASONS[m.group(1)]
    if m:
        return f"the integrator stopped ({m.group(1)})"
    return "the integrator stopped"


def guarded(integ, what: str, advice: str = DESIGN_ADVICE):
    """``integ`` (a CasADi integrator Function) as a callable of the same keyword arguments whose
    failure, or a result that is not finite, raises one-line InputError ``"{what} failed: reason; advice"``."""

    def call(**kwargs):
        with _captured() as text:
            try:
                res = integ(**kwargs)
            except RuntimeError as exc:
                reason = failure_reason(str(exc) + "".join(text.kept))
                raise InputError(f"{what} failed: {reason}; {advice}") from None
        for k in ("xf", "zf"):
            if k in res and not np.all(np.isfinite(np.asarray(res[k]))):
                raise InputError(f"{what} failed: its states stopped being finite numbers; {advice}")
        if text.kept:
            sys.stderr.write("".join(text.kept))
        return res

    return call
