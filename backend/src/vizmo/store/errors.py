"""What the store refuses, as exceptions the API turns into 4xx answers."""

from __future__ import annotations


class StoreError(Exception):
    """Base of the store's refusals; ``detail`` is extra JSON-friendly context."""

    def __init__(self, message: str, **detail: object) -> None:
        super().__init__(message)
        self.message = message
        self.detail = detail


class NotFoundError(StoreError):
    pass


class ConflictError(StoreError):
    """A stale save (its base is not the file's head), or a name already taken."""


class InvalidInputError(StoreError):
    """A hostile or malformed name, an oversized upload, a broken archive."""
