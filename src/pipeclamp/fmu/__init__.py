"""FMU export (issue 12): a hand as a Functional Mock-up Unit that any FMI tool can run.

:func:`export_fmu` writes one ``.fmu`` file (FMI 2.0 or 3.0; Model Exchange, Co-Simulation or
both; the hydraulic drive under a valve command, or the equivalent model under a cylinder force):
its model description, C sources and documentation derived by ``python -m pipeclamp_derive fmu``
in a separate process (this runtime never imports SymPy; see ``derive/codegen_fmu.py``), and a
binary for this platform compiled here with the system compiler against the FMI headers that
FMPy ships (:mod:`.binary`). ``pipeclamp fmu`` is its command line.
"""

from .binary import fmi_headers, platform_folder
from .export import DRIVES, FMI_VERSIONS, KINDS, FmuExport, export_fmu

__all__ = ["export_fmu", "FmuExport", "FMI_VERSIONS", "KINDS", "DRIVES", "fmi_headers", "platform_folder"]
