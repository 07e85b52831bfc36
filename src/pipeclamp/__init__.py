"""pipeclamp: kinematics and dynamics of the clamping manipulator of a drill-pipe racking robot.

Data flows one way: design file -> derive (SymPy, build time) -> generated
(CasADi functions, C code, reports) -> this runtime (numpy + CasADi) -> results.

Quick start::

    import pipeclamp
    hand = pipeclamp.load_design().hand("master")
    st = hand.state(0.22, sdot=0.013)
    st.phi1, st.dphi1, st.force          # rad, rad/s, N
"""

from .errors import DesignError, GeneratedCodeError, InfeasibleError, InputError, PipeclampError

__version__ = "0.1.0"

#: Names taken from their modules on first use (PEP 562), so that ``import pipeclamp`` (and the
#: command line's start) loads no numerical library until a function needs it.
_LAZY = {"Design": ".design", "Hand": ".design", "load_design": ".design", "pipes": None}


def __getattr__(name: str):
    """``Design``, ``Hand``, ``load_design``, and every public module (``pipeclamp.forward``, ...) on
    first use, as if imported."""
    import importlib
    import importlib.util

    if name in _LAZY or (not name.startswith("_") and importlib.util.find_spec(f"{__name__}.{name}") is not None):
        module = importlib.import_module(_LAZY.get(name) or f".{name}", __name__)
        value = getattr(module, name) if _LAZY.get(name) else module
        globals()[name] = value
        return value
    raise AttributeError(f"module 'pipeclamp' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_LAZY))

__all__ = ["Design", "Hand", "load_design", "DesignError", "InputError", "InfeasibleError", "GeneratedCodeError", "PipeclampError", "pipes", "__version__"]
