"""What the client raises: the service's JSON errors as :class:`ApiError` (a refused save as
:class:`StaleRevision`), and :class:`JobTimeoutError` when a wait runs out."""

from __future__ import annotations

import json
from typing import Any

import httpx2


class ApiError(Exception):
    """A refusal of the service: its status and the fields of its JSON error body
    ``{"error", "message", "file", "line", "detail"}``."""

    def __init__(  # noqa: PLR0917 - the fields of the JSON body, in its order
        self,
        status: int,
        error: str,
        message: str,
        file: str | None = None,
        line: int | None = None,
        detail: Any = None,
    ) -> None:
        super().__init__(message)
        self.status, self.error, self.message = status, error, message
        self.file, self.line, self.detail = file, line, detail

    def __str__(self) -> str:
        where = ""
        if self.file is not None and not self.message.startswith(self.file):
            where = f"{self.file}:{self.line}: " if self.line is not None else f"{self.file}: "
        return f"{where}{self.message} ({self.status} {self.error})"

    def __repr__(self) -> str:
        return (
            f"{type(self).__name__}(status={self.status}, error={self.error!r}, "
            f"message={self.message!r}, file={self.file!r}, line={self.line!r}, "
            f"detail={self.detail!r})"
        )


class StaleRevision(ApiError):  # noqa: N818 - named for what it says, as the API docs do
    """A save (or delete, or restore) named a revision that is no longer the newest: someone
    saved meanwhile. ``current_revision`` is the newest one now."""

    def __init__(
        self, current_revision: int, *, path: str | None, message: str, detail: Any = None
    ) -> None:
        if detail is None:
            detail = {"path": path, "current_revision": current_revision}
        super().__init__(409, "conflict", message, detail=detail)
        self.current_revision, self.path = current_revision, path


class JobTimeoutError(TimeoutError):
    """A job had not ended when a wait for it ran out of time."""

    def __init__(self, job_id: str, state: str, seconds: float) -> None:
        super().__init__(f"job {job_id} is still {state} after {seconds:g} s")
        self.job_id, self.state, self.seconds = job_id, state, seconds


def error_of(response: httpx2.Response) -> ApiError:
    """The error a failed response stands for: the fields of its JSON error body, or (from
    something other than the service, say a proxy) its status and the start of its text."""
    status = response.status_code
    try:
        body = json.loads(response.content)
    except ValueError:
        body = None
    if not (
        isinstance(body, dict)
        and isinstance(body.get("error"), str)
        and isinstance(body.get("message"), str)
    ):
        text = response.text.strip().splitlines()
        first = text[0][:200] if text else response.reason_phrase or "no message"
        return ApiError(status, f"http_{status}", first)
    error: str = body["error"]
    message: str = body["message"]
    file = body.get("file")
    line = body.get("line")
    detail = body.get("detail")
    if status == 409 and isinstance(detail, dict):
        current = detail.get("current_revision")
        if isinstance(current, int) and not isinstance(current, bool):
            path = detail.get("path")
            named = path if isinstance(path, str) else None
            return StaleRevision(current, path=named, message=message, detail=detail)
    return ApiError(
        status,
        error,
        message,
        file if isinstance(file, str) else None,
        line if isinstance(line, int) and not isinstance(line, bool) else None,
        detail,
    )
