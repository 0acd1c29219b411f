"""The pictures drawn lately, by what they show, so that the same request is answered
without drawing again; within a byte budget, the least recently used dropped first."""

from __future__ import annotations

import threading
from collections import OrderedDict

MIB = 1024 * 1024


class PictureCache:
    def __init__(self, max_bytes: int = 64 * MIB) -> None:
        self.max_bytes = max_bytes
        self._pictures: OrderedDict[str, bytes] = OrderedDict()
        self._bytes = 0
        self._lock = threading.Lock()

    def get(self, key: str) -> bytes | None:
        with self._lock:
            found = self._pictures.get(key)
            if found is not None:
                self._pictures.move_to_end(key)
            return found

    def put(self, key: str, picture: bytes) -> None:
        """Keep a picture (one larger than the whole budget is not kept)."""
        if len(picture) > self.max_bytes:
            return
        with self._lock:
            old = self._pictures.pop(key, None)
            self._bytes += len(picture) - (0 if old is None else len(old))
            self._pictures[key] = picture
            while self._bytes > self.max_bytes:
                _, dropped = self._pictures.popitem(last=False)
                self._bytes -= len(dropped)
