"""A Griffe extension (mkdocs.yml's mkdocstrings ``extensions``): the interactive examples of a
docstring (lines from ``>>>`` to the next blank line) shown as Python console code blocks, not read
as Markdown (where ``[a][:2]`` would be a reference link)."""

from __future__ import annotations

import griffe


def fence_doctests(text: str) -> str:
    """``text`` with each run of ``>>>`` lines and their output in a ``pycon`` fence."""
    out, block = [], []
    for line in text.splitlines():
        if block and not line.strip():
            out += ["```pycon", *block, "```"]
            block = []
        if block or line.lstrip().startswith(">>>"):
            block.append(line)
        else:
            out.append(line)
    if block:
        out += ["```pycon", *block, "```"]
    return "\n".join(out)


class DoctestBlocks(griffe.Extension):
    def on_object(self, *, obj, **kwargs) -> None:
        if obj.docstring is not None and ">>>" in obj.docstring.value:
            obj.docstring.value = fence_doctests(obj.docstring.value)
