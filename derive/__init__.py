"""pipeclamp_derive: build-time derivation (SymPy) and code generation for pipeclamp.

design file -> (this package) -> generated/ -> pipeclamp runtime. The runtime
never imports this package or SymPy.
"""

#: Version of the derivation; written into every generated file.
DERIVE_VERSION = "0.2.0"
