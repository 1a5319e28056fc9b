"""A small memo of what the swing prediction and planning compute from a pose alone (the
swings' frames and their poses relative to the floor frame), kept across walkers and
decisions (issue 17): in a crowd, walkers standing or walking the same way predict and make
the same swings from poses equal to the bit (lane_25: about a third of the predictions, most
of the swings made), and only where each stands differs."""

from __future__ import annotations

import numpy as np


class Memo:
    """Values under keys that hold their inputs' bytes (so a hit is exactly what the
    computation would give), put in groups (a batch's rows) and forgotten a group at a time,
    the oldest first once ``cap`` groups are kept. The values are never written to: the
    arrays in them (in tuples and lists, at any depth) are made read-only as they are put, so
    that a caller writing into a value it was handed fails there instead of changing what
    the memo hands every other walker."""

    def __init__(self, cap: int):
        self.cap = int(cap)
        self._values: dict = {}
        self._groups: list[list] = []  # each group's keys, the oldest first

    def get(self, key):
        """The value under ``key``, or None."""
        return self._values.get(key)

    def put(self, key, value) -> None:
        """``value`` under ``key``, a group of its own."""
        self.put_all([key], [value])

    def put_all(self, keys: list, values: list) -> None:
        """Each of ``values`` under its key of ``keys``, as one group."""
        while len(self._groups) >= self.cap:
            try:
                old = self._groups.pop(0)
            except IndexError:  # emptied meanwhile (another thread's simulation)
                break
            for key in old:
                self._values.pop(key, None)
        for value in values:
            _freeze(value)
        self._groups.append(list(keys))
        self._values.update(zip(keys, values))

    def clear(self) -> None:
        self._values.clear()
        self._groups.clear()


def _freeze(value) -> None:
    """Make the arrays in ``value`` (an array, or tuples and lists of them) read-only."""
    if isinstance(value, np.ndarray):
        value.flags.writeable = False
    elif isinstance(value, (tuple, list)):
        for v in value:
            _freeze(v)
