"""Design files: the frozen design description, loading and validation.

A design is a TOML file (see ``data/reference.toml``, the embedded reference design, for the
format and its conventions). The package is split by concern:

* :mod:`.schema`: the description (:class:`Design`, :class:`Hand`, :class:`Cylinder`, ...), the
  file's field names, units and ranges (:data:`RANGES`), and :func:`write_toml`;
* :mod:`.parse`: reading a file (:func:`load_design`, :func:`parse_design`), every field checked
  as it is read, one-line :class:`~pipeclamp.errors.DesignError` naming the hand and the field;
* :mod:`.validate`: the checks against the linkage (assembly over the stroke, the assembly
  branch, the pipe's centre and the claw);
* :mod:`.fix`: ``pipeclamp design fix``, the derived fields an edit made stale rewritten in place.

Every name is importable from ``pipeclamp.design`` itself, as before the split.
"""

from ..contact.claw import KINDS as CLAW_KINDS, Claw, ContactSettings
from ..errors import DesignError, InputError, printable, shown, shown_path
from ..loop import LoopSpec, check_name, parse_loop
from .schema import (_CYLINDER_DRIVE, _CYLINDER_KEYS, _HAND_FIXED, _HAND_LATER, _HAND_OPTIONAL, _MECHANICS, _PIN_KEYS,
                     _TABLE1_KEYS, _TOP_KEYS, _VALVE_KEYS, BRANCH_NAMES, BRANCH_TOLERANCE_DEG, BUILTIN_LOOPS, CLAWS,
                     DRIVE_DEFAULTS, LINE_TOLERANCE, MAX_DESIGN_BYTES, MAX_HANDS, MAX_LOOPS, MIN_STROKE, PAPER_ORDER, RANGES,
                     SINGULAR_TOLERANCE, STROKE_CHECK_POINTS, Cylinder, Design, Friction, Hand, Hydraulics,
                     PinRadii, Table1Motion, Valve, _evaluate_state, _hex_floats, _load_builtin_loops, _named,
                     default_valve, design_name, write_toml)
from .parse import (_is_number, _no_unknown, _number, _optional_numbers, _pair, _parse_claw, _parse_contact,
                    _parse_cylinder_drive, _parse_hydraulics_drive, _parse_valve, _table, hand_from_json, load_design,
                    parse_design, parse_hand, read_design_file, reference_design_text)
from .validate import branch_signs, check_assembly, check_claw

#: The name of the module before the split (pipeclamp/design.py), under which older code finds it.
_parse_hand = parse_hand

__all__ = [
    "BRANCH_NAMES", "BRANCH_TOLERANCE_DEG", "BUILTIN_LOOPS", "CLAWS", "CLAW_KINDS", "Claw", "ContactSettings", "Cylinder",
    "DRIVE_DEFAULTS", "Design", "DesignError", "Friction", "Hand", "Hydraulics", "InputError",
    "LINE_TOLERANCE", "LoopSpec", "MAX_DESIGN_BYTES", "MAX_HANDS", "MAX_LOOPS", "MIN_STROKE", "PAPER_ORDER", "PinRadii", "RANGES",
    "SINGULAR_TOLERANCE", "STROKE_CHECK_POINTS", "Table1Motion", "Valve", "check_name", "default_valve", "design_name",
    "hand_from_json", "load_design", "parse_design", "parse_loop", "printable", "read_design_file",
    "reference_design_text", "shown", "shown_path", "write_toml",
]
