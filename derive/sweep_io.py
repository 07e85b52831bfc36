"""The outputs of the sweep's kernels (:mod:`.sweep`), as names, units and meanings: what the code
generators need of the sweep without SymPy."""

#: The outputs of the sweep's point kernel, in order: (name, unit, meaning).
POINT_OUT = (
    ("dphi1_ds", "rad/m", "velocity ratio d(phi1)/ds"),
    ("link_cross", "1", "sine of the angle from the first link of unknown angle to the second"),
    ("link_dot", "1", "cosine of that angle"),
    ("closure_sum", "m^2", "(|a| + |b|)^2 - |d|^2, >= 0 where the links reach"),
    ("closure_diff", "m^2", "|d|^2 - (|a| - |b|)^2, >= 0 where the links reach"),
)
#: The output of the sweep's force kernel.
FORCE_OUT = (("force", "N", "cylinder force of the whole hand (equivalent model)"),)
