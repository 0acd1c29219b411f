"""A limit on how often one client may call: a token bucket per client (its address), for
what is served without a login."""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable

from .problems import ApiError

MAX_CLIENTS = 10_000
"""Buckets kept at most; beyond that the full ones (clients quiet long enough) are dropped."""


class RateLimit:
    def __init__(
        self, per_minute: int, burst: int, clock: Callable[[], float] = time.monotonic
    ) -> None:
        self.rate = per_minute / 60.0
        self.burst = float(burst)
        self.clock = clock
        self.buckets: dict[str, tuple[float, float]] = {}
        """Client -> (tokens, when counted)."""
        self.lock = threading.Lock()

    def take(self, client: str) -> None:
        """One call of ``client``: a 429 naming when to come back when its bucket is empty."""
        with self.lock:
            now = self.clock()
            tokens, then = self.buckets.get(client, (self.burst, now))
            tokens = min(self.burst, tokens + (now - then) * self.rate)
            if tokens < 1.0:
                wait = math.ceil((1.0 - tokens) / self.rate)
                self.buckets[client] = (tokens, now)
                raise ApiError(
                    429,
                    "rate_limited",
                    f"too many requests from this client: try again in {wait} s",
                    detail={"retry_after": wait},
                    headers={"Retry-After": str(wait)},
                )
            self.buckets[client] = (tokens - 1.0, now)
            if len(self.buckets) > MAX_CLIENTS:
                self._forget_full(now)

    def _forget_full(self, now: float) -> None:
        full = [
            c for c, (t, then) in self.buckets.items() if t + (now - then) * self.rate >= self.burst
        ]
        for client in full:
            del self.buckets[client]
