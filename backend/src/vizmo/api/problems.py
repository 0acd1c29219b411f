"""Errors as JSON: every refusal is ``{"error", "message", "file", "line", "detail"}`` with
a 4xx status; bad input never becomes a 500."""

from __future__ import annotations

import logging
from typing import Any

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from pydantic import BaseModel, Field
from starlette.exceptions import HTTPException as StarletteHTTPException

from vizmo.errors import FormatError
from vizmo.store.errors import ConflictError, InvalidInputError, NotFoundError, StoreError

from .security import policy_headers


class ApiError(Exception):
    def __init__(
        self,
        status: int,
        error: str,
        message: str,
        *,
        file: str | None = None,
        line: int | None = None,
        detail: Any = None,
        headers: dict[str, str] | None = None,
    ) -> None:
        super().__init__(message)
        self.status, self.error, self.message = status, error, message
        self.file, self.line, self.detail, self.headers = file, line, detail, headers


def not_authenticated() -> ApiError:
    return ApiError(401, "not_authenticated", "log in or send an API token")


def forbidden(message: str) -> ApiError:
    return ApiError(403, "forbidden", message)


def not_found(message: str = "not found") -> ApiError:
    return ApiError(404, "not_found", message)


class ErrorBody(BaseModel):
    """What every refusal and error answers, whatever its status."""

    error: str = Field(description="what kind: invalid, not_found, conflict, format_error, ...")
    message: str = Field(description="what went wrong, for a person")
    file: str | None = Field(description="the file at fault, when one is")
    line: int | None = Field(description="its line, when one is known")
    detail: Any = Field(description="more, by kind (a format error's column, 422's problems)")


def body(
    error: str,
    message: str,
    *,
    file: str | None = None,
    line: int | None = None,
    detail: Any = None,
) -> dict[str, Any]:
    return {"error": error, "message": message, "file": file, "line": line, "detail": detail}


def _response(error: ApiError) -> JSONResponse:
    content = body(
        error.error, error.message, file=error.file, line=error.line, detail=error.detail
    )
    return JSONResponse(content, status_code=error.status, headers=error.headers)


def from_store(error: StoreError) -> ApiError:
    detail = error.detail or None
    named = error.detail.get("file")
    file = named if isinstance(named, str) else None
    if isinstance(error, NotFoundError):
        return ApiError(404, "not_found", error.message, detail=detail)
    if isinstance(error, ConflictError):
        return ApiError(409, "conflict", error.message, detail=detail)
    if isinstance(error, InvalidInputError):
        return ApiError(400, "invalid", error.message, file=file, detail=detail)
    return ApiError(400, "invalid", error.message, detail=detail)


def from_format(error: FormatError) -> ApiError:
    return ApiError(
        422, "format_error", str(error), file=error.file, line=error.line, detail=error.to_dict()
    )


logger = logging.getLogger("vizmo.api")

_STATUS_CODES = {
    400: "bad_request",
    401: "not_authenticated",
    403: "forbidden",
    404: "not_found",
    405: "method_not_allowed",
    409: "conflict",
    413: "too_large",
    415: "unsupported_media_type",
    428: "precondition_required",
}


def install(app: FastAPI) -> None:
    """Register the handlers that turn every error into the JSON shape."""

    @app.exception_handler(ApiError)
    async def _api(_request: Request, error: ApiError) -> JSONResponse:
        return _response(error)

    @app.exception_handler(StoreError)
    async def _store(_request: Request, error: StoreError) -> JSONResponse:
        return _response(from_store(error))

    @app.exception_handler(FormatError)
    async def _format(_request: Request, error: FormatError) -> JSONResponse:
        return _response(from_format(error))

    @app.exception_handler(RequestValidationError)
    async def _validation(_request: Request, error: RequestValidationError) -> JSONResponse:
        problems = [
            {"location": [str(part) for part in item["loc"]], "message": item["msg"]}
            for item in error.errors()
        ]
        first = problems[0] if problems else {"location": [], "message": "invalid request"}
        message = f"{'.'.join(first['location'])}: {first['message']}"
        return JSONResponse(body("invalid", message, detail=problems), status_code=422)

    @app.exception_handler(Exception)
    async def _internal(request: Request, error: Exception) -> JSONResponse:
        """A bug, not bad input: still answered in the one error shape (and logged), with
        the security policy's headers, as Starlette answers it outside every middleware,
        and the connection closed."""
        logger.exception("internal error", exc_info=error)
        https = request.app.state.services.settings.secure_cookies
        headers = {k.decode(): v.decode() for k, v in policy_headers(request.url.path, https=https)}
        # uvicorn drops the connection after an unhandled error: say so, or the client's
        # next request on it is reset.
        headers["Connection"] = "close"
        return JSONResponse(
            body("internal", f"internal error: {type(error).__name__}"),
            status_code=500,
            headers=headers,
        )

    @app.exception_handler(StarletteHTTPException)
    async def _http(_request: Request, error: StarletteHTTPException) -> JSONResponse:
        code = _STATUS_CODES.get(error.status_code, "error")
        return JSONResponse(
            body(code, str(error.detail)),
            status_code=error.status_code,
            headers=getattr(error, "headers", None),
        )
