"""Content-addressed blobs on disk: a file's bytes are stored once under their SHA-256,
whatever the number of revisions and workspaces that hold them."""

from __future__ import annotations

import hashlib
from pathlib import Path

from vizmo.formats.textio import write_bytes_atomic


class BlobStore:
    def __init__(self, root: Path) -> None:
        self.root = root
        root.mkdir(parents=True, exist_ok=True)

    def path(self, digest: str) -> Path:
        return self.root / digest[:2] / digest[2:]

    def put(self, data: bytes) -> str:
        """Store ``data`` (atomically: a reader never sees half a blob) and return its hash."""
        digest = hashlib.sha256(data).hexdigest()
        target = self.path(digest)
        if target.exists():
            return digest
        write_bytes_atomic(target, data)
        return digest

    def get(self, digest: str) -> bytes:
        return self.path(digest).read_bytes()
