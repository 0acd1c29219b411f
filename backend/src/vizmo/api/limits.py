"""Upload size limits: a request that declares too large a body is refused before it is
read, a body without a Content-Length (chunked) is refused as soon as it has come past the
limit, whichever route reads it, and every part is read with a bound (a missing or lying
Content-Length gains nothing)."""

from __future__ import annotations

from fastapi import Request, UploadFile
from fastapi.responses import JSONResponse
from starlette.exceptions import HTTPException
from starlette.types import ASGIApp, Message, Receive, Scope, Send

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
    room for multipart framing), and for one whose body, however sent, grows past it: the
    body stops being read there, so a chunked body is never buffered (or spooled to disk)
    beyond the limit."""

    def __init__(self, app: ASGIApp, limit: int, slack: int) -> None:
        self.app, self.limit, self.slack = app, limit, slack

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        bound = self.limit + self.slack
        declared = dict(scope["headers"]).get(b"content-length")
        if declared is not None and declared.isdigit() and int(declared) > bound:
            error = too_large(self.limit)
            response = JSONResponse(body(error.error, error.message), status_code=413)
            await response(scope, receive, send)
            return
        received = 0

        async def limited() -> Message:
            """The next part of the body; past the bound, an HTTPException, which FastAPI's
            body parsing passes on and the app's handler answers with the ErrorBody."""
            nonlocal received
            message = await receive()
            if message["type"] == "http.request":
                received += len(message.get("body", b""))
                if received > bound:
                    raise HTTPException(413, too_large(self.limit).message)
            return message

        await self.app(scope, limited, send)
