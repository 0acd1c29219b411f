"""Upload size limits: a request that declares too large a body is refused before it is
read, a body without a Content-Length (chunked) is refused as soon as it has come past the
limit, whichever route reads it, and every part is read with a bound (a missing or lying
Content-Length gains nothing). Only a caller who is logged in may send more than
:data:`ANONYMOUS_BODY`."""

from __future__ import annotations

from fastapi import Request, UploadFile
from fastapi.responses import JSONResponse
from starlette.concurrency import run_in_threadpool
from starlette.exceptions import HTTPException
from starlette.requests import HTTPConnection
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from .auth import identify
from .problems import ApiError, body
from .services import Services

ANONYMOUS_BODY = 1024 * 1024
"""Bytes of body a caller who is not logged in may send (a login, a route on a public
campus: a few hundred). A larger body, or one of unknown size, is read only once the caller
is known, since the app reads a request's body before it looks at who sent it: anyone could
otherwise make it parse half a gigabyte of JSON."""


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
    beyond the limit. 401 for a body over :data:`ANONYMOUS_BODY` (or of unknown size) from a
    caller who is not logged in."""

    def __init__(self, app: ASGIApp, limit: int, slack: int, services: Services) -> None:
        self.app, self.limit, self.slack, self.services = app, limit, slack, services

    def _known(self, scope: Scope) -> bool:
        return identify(self.services, HTTPConnection(scope)) is not None

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        bound = self.limit + self.slack
        headers = dict(scope["headers"])
        declared = headers.get(b"content-length")
        size = int(declared) if declared is not None and declared.isdigit() else 0
        unknown = b"chunked" in headers.get(b"transfer-encoding", b"").lower()
        refused: ApiError | None = None
        if size > bound:
            refused = too_large(self.limit)
        elif (unknown or size > ANONYMOUS_BODY) and not await run_in_threadpool(self._known, scope):
            message = f"log in or send an API token to send over {ANONYMOUS_BODY} bytes"
            refused = ApiError(401, "not_authenticated", message)
        if refused is not None:
            response = JSONResponse(
                body(refused.error, refused.message), status_code=refused.status
            )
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
