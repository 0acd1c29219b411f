"""Credentials kept out of logs: a query parameter that carries one (the WebSocket's
``?token=``), or a password in a URL (``redis://:password@host``), is replaced by
``[redacted]`` in every record the filter sees."""

from __future__ import annotations

import logging
import re

SECRETS = [
    # A query parameter that carries a credential (?token=, ?csrf_token=, ?password=).
    (
        re.compile(r"(?i)(?:(?<=[?&;\s])|^)([\w-]*(?:token|password|secret|csrf))=[^&\s\"'#]+"),
        r"\1=[redacted]",
    ),
    # A password in a URL (redis://:password@host, postgresql://user:password@host).
    (re.compile(r"(://[^:/@\s]*):[^\s/?#]+@"), r"\1:[redacted]@"),
]


def redacted(text: str) -> str:
    """``text`` with credentials in query strings and URLs replaced by ``[redacted]``."""
    for pattern, replacement in SECRETS:
        text = pattern.sub(replacement, text)
    return text


class RedactSecrets(logging.Filter):
    """A log filter that redacts credentials (see :func:`redacted`) from every record: its
    arguments (uvicorn's access lines are formatted from them), its message when that holds
    one (then formatted whole, so that no argument is left over), and its traceback."""

    def filter(self, record: logging.LogRecord) -> bool:
        if isinstance(record.args, tuple):
            record.args = tuple(redacted(a) if isinstance(a, str) else a for a in record.args)
        elif isinstance(record.args, dict):
            record.args = {
                k: redacted(v) if isinstance(v, str) else v for k, v in record.args.items()
            }
        if isinstance(record.msg, str) and redacted(record.msg) != record.msg:
            record.msg, record.args = redacted(record.getMessage()), ()
        if record.exc_info and not record.exc_text:
            record.exc_text = redacted(logging.Formatter().formatException(record.exc_info))
        return True
