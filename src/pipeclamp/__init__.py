"""pipeclamp: kinematics and dynamics of the clamping manipulator of a drill-pipe racking robot.

Data flows one way: design file -> derive (SymPy, build time) -> generated
(CasADi functions, C code, reports) -> this runtime (numpy + CasADi) -> results.

Quick start::

    import pipeclamp
    hand = pipeclamp.load_design().hand("master")
    st = hand.state(0.22, sdot=0.013)
    st.phi1, st.dphi1, st.force          # rad, rad/s, N
"""

from .design import Design, Hand, load_design
from . import pipes
from .errors import DesignError, GeneratedCodeError, InfeasibleError, InputError, PipeclampError

__version__ = "0.1.0"

__all__ = ["Design", "Hand", "load_design", "DesignError", "InputError", "InfeasibleError", "GeneratedCodeError", "PipeclampError", "pipes", "__version__"]
