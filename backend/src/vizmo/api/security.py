"""The headers of the web app's security policy, which every answer carries: what the pages
may load and run, no framing, no sniffing, HTTPS only once it is served over HTTPS.

The pages load nothing from elsewhere: scripts, styles, workers and connections (the API
and its WebSocket) are the app's own; pictures and movies may also be ``blob:`` URLs (the
renderer's PNGs, the movies the browser encodes). Mantine writes inline styles, so styles
may be inline; scripts may not. The API docs page loads Swagger UI from its CDN and gets a
policy that allows it.
"""

from __future__ import annotations

from starlette.types import ASGIApp, Message, Receive, Scope, Send

PAGE_POLICY = "; ".join(
    [
        "default-src 'self'",
        "script-src 'self'",
        "style-src 'self' 'unsafe-inline'",
        "img-src 'self' data: blob:",
        "media-src 'self' blob:",
        "font-src 'self' data:",
        "connect-src 'self'",
        "worker-src 'self' blob:",
        "object-src 'none'",
        "base-uri 'self'",
        "form-action 'self'",
        "frame-ancestors 'none'",
    ]
)
DOCS = "/api/v1/docs"
"""Where the app serves its API docs (their page gets :data:`DOCS_POLICY`)."""
DOCS_CDN = "https://cdn.jsdelivr.net"
DOCS_POLICY = (
    f"default-src 'self'; script-src 'self' 'unsafe-inline' {DOCS_CDN}; "
    f"style-src 'self' 'unsafe-inline' {DOCS_CDN}; img-src 'self' data: https:; "
    "frame-ancestors 'none'"
)
COMMON_HEADERS = [
    (b"x-content-type-options", b"nosniff"),
    (b"x-frame-options", b"DENY"),
    (b"referrer-policy", b"same-origin"),
    (b"cross-origin-opener-policy", b"same-origin"),
    (b"permissions-policy", b"camera=(), microphone=(), geolocation=()"),
]
HSTS = (b"strict-transport-security", b"max-age=31536000")


def policy_headers(path: str, *, https: bool) -> list[tuple[bytes, bytes]]:
    """The policy's headers of an answer to ``path`` (HSTS when served over HTTPS, which
    secure cookies say)."""
    policy = DOCS_POLICY if path.startswith(DOCS) else PAGE_POLICY
    return [
        *COMMON_HEADERS,
        *([HSTS] if https else []),
        (b"content-security-policy", policy.encode()),
    ]


class SecurityHeaders:
    """ASGI middleware: the policy's headers on every HTTP answer, keeping any an answer set
    itself. (The answer to an unhandled error is made outside any middleware: its handler
    adds them itself.)"""

    def __init__(self, app: ASGIApp, *, https: bool) -> None:
        self.app, self.https = app, https

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        added = policy_headers(scope["path"], https=self.https)

        async def sending(message: Message) -> None:
            if message["type"] == "http.response.start":
                present = {name.lower() for name, _ in message.get("headers", [])}
                message["headers"] = [
                    *message.get("headers", []),
                    *((name, value) for name, value in added if name not in present),
                ]
            await send(message)

        await self.app(scope, receive, sending)
