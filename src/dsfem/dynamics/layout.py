"""Packed layouts: the named slots of the small arrays that compiled code exchanges.

    IFLAGS = Layout("iflags", "F_", [("F_INERTIA", "inertia coupling on"), ...])
    (F_INERTIA, ...) = IFLAGS          # the slot offsets, as module constants numba freezes
    IFLAGS.check(globals())            # the constants are the declared slots, in order
    N_IFLAGS = IFLAGS.size             # the length, derived

A layout is declared once, as a sequence of (name, description) or (name, description, size)
entries; its length and every offset follow from it, and its documentation
(docs/theory/integrators.md) is checked against ``markdown()`` by the tests. Numba reads module
constants as compile-time values, so the slots are still plain integers where they are used.
"""

from __future__ import annotations

import keyword


class Layout:
    """The named slots of one packed array (offsets in declaration order, sizes default 1)."""

    def __init__(self, array: str, prefix: str, entries):
        self.array = array
        self.prefix = prefix
        self.names: list[str] = []
        self.docs: list[str] = []
        self.sizes: list[int] = []
        self.offsets: list[int] = []
        offset = 0
        # a bad declaration is a bug in dsfem, not bad input: RuntimeError
        for entry in entries:
            name, doc, size = (tuple(entry) + (1,))[:3]
            if not (name.isidentifier() and not keyword.iskeyword(name)
                    and name.startswith(prefix) and name.isupper()):
                raise RuntimeError(f"{array}: slot name {name!r} must be an upper-case identifier "
                                 f"starting with {prefix!r}")
            if name in self.names:
                raise RuntimeError(f"{array}: slot {name!r} declared twice")
            if not isinstance(size, int) or size < 1:
                raise RuntimeError(f"{array}: slot {name!r} has size {size!r}; must be >= 1")
            if not doc:
                raise RuntimeError(f"{array}: slot {name!r} needs a description")
            self.names.append(name)
            self.docs.append(doc)
            self.sizes.append(size)
            self.offsets.append(offset)
            offset += size
        self.size = offset

    def __len__(self) -> int:
        return len(self.names)

    def __iter__(self):
        return iter(self.offsets)

    def __getitem__(self, name: str) -> int:
        return self.offsets[self.names.index(name)]

    def check(self, namespace: dict) -> None:
        """Raise RuntimeError (a bug in a declaration) unless every declared name is bound in
        namespace to its offset (the unpacking that makes the module constants lists the slots
        in their declared order)."""
        for name, offset in zip(self.names, self.offsets):
            if namespace.get(name) != offset:
                raise RuntimeError(f"{self.array}: {name} is {namespace.get(name)!r}, declared at "
                                 f"offset {offset}")

    def markdown(self) -> str:
        """The layout as a Markdown table (offset, name, size, meaning)."""
        rows = [f"| offset | `{self.array}` slot | size | meaning |", "| --- | --- | --- | --- |"]
        for name, doc, size, offset in zip(self.names, self.docs, self.sizes, self.offsets):
            rows.append(f"| {offset} | `{name}` | {size} | {doc} |")
        return "\n".join(rows)
