"""A limit on how often one client may call: a token bucket per client (its address), for
what is served without a login."""

from __future__ import annotations

import math
import threading
import time
from collections import OrderedDict
from collections.abc import Callable

from fastapi import Request

from .problems import ApiError
from .services import Services

MAX_CLIENTS = 10_000
"""Buckets kept at most; beyond that the least recently seen client's is dropped (it comes
back with a full bucket, as after a quiet while)."""


class RateLimit:
    def __init__(
        self,
        per_minute: int,
        burst: int,
        clock: Callable[[], float] = time.monotonic,
        what: str = "requests",
    ) -> None:
        if per_minute <= 0 or burst < 1:
            raise ValueError("a rate limit needs calls a minute > 0 and a burst of at least 1")
        self.rate = per_minute / 60.0
        self.burst = float(burst)
        self.clock, self.what = clock, what
        """What is counted, as a refusal names it."""
        self.buckets: OrderedDict[str, tuple[float, float]] = OrderedDict()
        """Client -> (tokens, when counted), the least recently seen first."""
        self.lock = threading.Lock()

    def take(self, client: str, cost: float = 1.0) -> None:
        """A call of ``client`` that costs ``cost`` tokens: a 429 naming when to come back
        when too few are left. A call costlier than a full bucket is made once the bucket is
        full, and leaves it in debt for as long as the rest takes to come back."""
        needed = min(cost, self.burst)
        with self.lock:
            now = self.clock()
            tokens, then = self.buckets.pop(client, (self.burst, now))
            tokens = min(self.burst, tokens + (now - then) * self.rate)
            allowed = tokens >= needed
            self.buckets[client] = (tokens - cost if allowed else tokens, now)
            if len(self.buckets) > MAX_CLIENTS:
                self.buckets.popitem(last=False)
        if not allowed:
            wait = math.ceil((needed - tokens) / self.rate)
            raise ApiError(
                429,
                "rate_limited",
                f"too many {self.what} for this client: try again in {wait} s",
                detail={"retry_after": wait},
                headers={"Retry-After": str(wait)},
            )

    def refund(self, client: str, cost: float = 1.0) -> None:
        """Give back what a call took, for a call that turned out not to count (a login
        that succeeded)."""
        with self.lock:
            if client in self.buckets:
                tokens, then = self.buckets[client]
                self.buckets[client] = (min(self.burst, tokens + cost), then)


def client_of(request: Request) -> str:
    """Who a rate limit counts a request against: its client's address."""
    return request.client.host if request.client else "unknown"


def rate_limit(services: Services, key: str, per_minute: int, burst: int, what: str) -> RateLimit:
    """The process' rate limit named ``key``, made on first use."""
    limit = services.cache.get(key)
    if limit is None:  # two first calls at once: setdefault keeps one of their limits
        limit = services.cache.setdefault(key, RateLimit(per_minute, burst, what=what))
    found: RateLimit = limit
    return found
