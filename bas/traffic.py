"""The walkers' shared table (the "smart table" of seed 4.3.2): what each walking actor will do
during its current swing, and who stands waiting. One table per world
(:attr:`bas.simulate.World.traffic`), so two worlds in one process never see each other's
walkers; a skill reaches it as ``ctx.world.traffic``.

Times are frames (floats: a swing's published instants fall between frames); floor points are
``(x, z)`` metres. Entries are keyed by the actor object, weakly, so an actor that leaves the
scene leaves the table too (a new actor of the same name starts with no entry).
"""

from __future__ import annotations

import weakref

import numpy as np

__all__ = ["Traffic"]


class Traffic:
    """What the walking actors of one world publish to each other."""

    def __init__(self) -> None:
        # actor -> (frames (N,), floor points (N, 2)): where its body will be during its swing
        self._intents: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
        # actor -> the frame until which it stands to wait (its track only closes the feet)
        self._standing: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
        # the walkers among each other (bas.skills.walking._crowd.Crowd), made at the first walk
        self.crowd = None

    def publish(self, actor, frames: np.ndarray, points: np.ndarray) -> None:
        """``actor``'s body will be at ``points`` (N, 2) at ``frames`` (N,), increasing."""
        self._intents[actor] = (frames, points)

    def intent(self, actor) -> tuple[np.ndarray, np.ndarray] | None:
        """The last ``(frames, points)`` ``actor`` published, or None."""
        return self._intents.get(actor)

    def stand(self, actor, until: int) -> None:
        """``actor`` stands waiting until frame ``until`` (exclusive)."""
        self._standing[actor] = until

    def walk_on(self, actor) -> None:
        """``actor`` no longer stands waiting (it swings a leg)."""
        self._standing.pop(actor, None)

    def standing_until(self, actor) -> int:
        """The frame until which ``actor`` stands waiting, -1 when it does not."""
        return self._standing.get(actor, -1)
