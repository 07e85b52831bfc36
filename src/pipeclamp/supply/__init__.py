"""The hydraulic supply (pressure-compensated pump, accumulator, relief valve, or an ideal source)
and the hoses between each hand's valve and cylinder (issue 22): :mod:`.model` (what they are and
how a hand reads its supply), :mod:`.parse` (the design file's tables), :mod:`.limits` (which limit
bounds a move's speed, named alike in every result), :mod:`.shared` (a pump supply several hands share, as one
state in a run where they move together)."""

from .model import LINE_DEFAULTS, OIL_VISCOSITY, SUPPLY_DEFAULTS, Accumulator, HandSupply, Lines, Supply, hand_supply

__all__ = ["Accumulator", "Supply", "Lines", "HandSupply", "hand_supply", "SUPPLY_DEFAULTS", "LINE_DEFAULTS",
           "OIL_VISCOSITY"]
