"""When each timed participant wants to be woken next: a heap with lazy invalidation.

``Peer.next_wake`` is the truth; heap entries that no longer match it (the wake moved earlier
because a frame arrived, or the peer left) are skipped when they reach the top. This keeps
"who is due at the next instant" O(log n) instead of a scan of every participant per instant.
"""

from __future__ import annotations

import heapq
import itertools

from bench.bus.server.peer import Peer


class WakeQueue:
    def __init__(self) -> None:
        self._heap: list[tuple[int, int, Peer]] = []
        self._tokens = itertools.count()

    def schedule(self, peer: Peer, when: int | None) -> None:
        """Set ``peer``'s next wake (None: only frames it asked for may wake it)."""
        peer.next_wake = when
        if when is not None:
            token = next(self._tokens)
            peer.wake_token = token
            heapq.heappush(self._heap, (when, token, peer))

    def earlier(self, peer: Peer, when: int) -> None:
        """Move ``peer``'s wake to ``when`` if that is sooner than what it has."""
        if peer.next_wake is None or when < peer.next_wake:
            self.schedule(peer, when)

    def _clean(self) -> None:
        heap = self._heap
        while heap:
            when, token, peer = heap[0]
            if peer.wake_token == token and peer.next_wake == when and not peer.gone:
                return
            heapq.heappop(heap)

    def earliest(self) -> int | None:
        self._clean()
        return self._heap[0][0] if self._heap else None

    def pop_due(self, now: int) -> list[Peer]:
        due: list[Peer] = []
        while True:
            self._clean()
            if not self._heap or self._heap[0][0] > now:
                return due
            peer = heapq.heappop(self._heap)[2]
            peer.next_wake = None
            due.append(peer)
