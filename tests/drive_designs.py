"""Design texts for the drive's tests: the reference design without its hydraulic circuit's data (the
valve's own physics, on an ideal source), and fragments replaced in it."""

import re

from conftest import REFERENCE_TEXT


def valve_only_text(text: str = REFERENCE_TEXT) -> str:
    """The reference design without its supply, valve and hose data: each hand on an ideal source at the
    supply pressure, the valve and dead volumes at their defaults, no hoses (the valve's own physics)."""
    text = re.sub(r"pump_flow = [^\n]*\n(\[hands\.\w+\.valve\][^\[]*)?(\[hands\.\w+\.lines\][^\[]*)?", "", text)
    text = re.sub(r"bulk_modulus = [^\n]*\n\[hydraulics\.supply\][^\[]*", "", text)
    tables = [line for line in text.splitlines() if line.startswith("[")]
    assert not [t for t in tables if ".supply]" in t or ".lines]" in t or ".valve]" in t], tables
    assert text.count("\n[friction]") == 1
    return text.replace("\n[friction]", "\n[hydraulics.supply]\nideal = true\n\n[friction]")


VALVE_ONLY = valve_only_text()


def replace_in_reference(old: str, new: str, text: str = VALVE_ONLY) -> str:
    """The valve-only design text (:func:`valve_only_text`) with one exact fragment replaced."""
    assert text.count(old) == 1, old
    return text.replace(old, new)

CYL = {"master": "cylinder = { bore = 0.100, rod = 0.045 }", "positioning": "cylinder = { bore = 0.063, rod = 0.040 }",
       "adjusting": "cylinder = { bore = 0.050, rod = 0.032 }"}


