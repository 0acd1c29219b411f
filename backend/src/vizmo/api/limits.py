"""Upload size limits: a request that declares too large a body is refused before it is
read, and every part is read with a bound (a missing or lying Content-Length gains
nothing)."""

from __future__ import annotations

from fastapi import Request, UploadFile
from fastapi.responses import JSONResponse
from starlette.types import ASGIApp, Receive, Scope, Send

from .problems import ApiError, body


def too_large(limit: int) -> ApiError:
    return ApiError(413, "too_large", f"the upload is larger than the limit of {limit} bytes")


def read_upload(file: UploadFile, limit: int, *, total_limit: int | None = None) -> bytes:
    """At most ``limit`` bytes of ``file`` (what is left of ``total_limit``, which the
    error names, when it is one of several)."""
    content = file.file.read(limit + 1)
    if len(content) > limit:
        raise too_large(limit if total_limit is None else total_limit)
    return content


async def read_body(request: Request, limit: int) -> bytes:
    chunks, size = [], 0
    async for chunk in request.stream():
        size += len(chunk)
        if size > limit:
            raise too_large(limit)
        chunks.append(chunk)
    return b"".join(chunks)


class BodyLimit:
    """ASGI middleware: 413 for a request whose Content-Length exceeds the limit (with some
    room for multipart framing)."""

    def __init__(self, app: ASGIApp, limit: int, slack: int) -> None:
        self.app, self.limit, self.slack = app, limit, slack

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] == "http":
            declared = dict(scope["headers"]).get(b"content-length")
            if (
                declared is not None
                and declared.isdigit()
                and int(declared) > self.limit + self.slack
            ):
                error = too_large(self.limit)
                response = JSONResponse(body(error.error, error.message), status_code=413)
                await response(scope, receive, send)
                return
        await self.app(scope, receive, send)
