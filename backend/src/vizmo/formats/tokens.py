"""Whitespace tokens with their line and column, for the PMPL/Vizmo text formats.

Shared rules (formats.md): tokens are separated by whitespace, line breaks carry no
meaning, and a ``#`` where a token would start skips the rest of the line, except for the
directive comments a format asks to keep (``#VIZMO_COLOR`` and the like), which become
tokens themselves.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable
from dataclasses import dataclass

from vizmo.errors import FormatError

_NUMBER = re.compile(r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?")  # unambiguous: linear
_INTEGER = re.compile(r"[+-]?\d+")


@dataclass(frozen=True, slots=True)
class Token:
    text: str
    line: int
    column: int


def tokenize(text: str, directives: Iterable[str] = ()) -> list[Token]:
    """Split ``text`` into tokens, dropping comments but keeping the named directives."""
    keep = tuple(d.upper() for d in directives)
    tokens: list[Token] = []
    for number, line in enumerate(text.splitlines(), start=1):
        column = 0
        for word in line.split():
            column = line.index(word, column)
            if word.startswith("#"):
                if word.upper() in keep:
                    tokens.append(Token(word.upper(), number, column + 1))
                    column += len(word)
                    continue
                break
            tokens.append(Token(word, number, column + 1))
            column += len(word)
    return tokens


def is_number(text: str) -> bool:
    return _NUMBER.fullmatch(text) is not None


def is_integer(text: str) -> bool:
    return _INTEGER.fullmatch(text) is not None


class TokenStream:
    """A cursor over tokens that raises :class:`FormatError` naming file, line and column."""

    def __init__(self, tokens: list[Token], file: str | None = None, end_line: int = 1) -> None:
        self.tokens = tokens
        self.file = file
        self.position = 0
        self.end_line = tokens[-1].line if tokens else end_line

    @classmethod
    def from_text(
        cls, text: str, file: str | None = None, directives: Iterable[str] = ()
    ) -> TokenStream:
        return cls(tokenize(text, directives), file, end_line=text.count("\n") + 1)

    @property
    def at_end(self) -> bool:
        return self.position >= len(self.tokens)

    def peek(self, offset: int = 0) -> Token | None:
        index = self.position + offset
        return self.tokens[index] if index < len(self.tokens) else None

    def peek_text(self, offset: int = 0) -> str:
        token = self.peek(offset)
        return token.text if token is not None else ""

    def peek_keyword(self, *words: str) -> bool:
        return self.peek_text().lower() in {w.lower() for w in words}

    def error(
        self, message: str, expected: str | None = None, token: Token | None = None
    ) -> FormatError:
        token = token if token is not None else self.peek()
        if token is None:
            return FormatError(
                message, file=self.file, line=self.end_line, expected=expected, found="end of file"
            )
        return FormatError(
            message,
            file=self.file,
            line=token.line,
            column=token.column,
            expected=expected,
            found=token.text,
        )

    def next(self, what: str = "a token") -> Token:
        token = self.peek()
        if token is None:
            raise self.error("unexpected end of file", what)
        self.position += 1
        return token

    def keyword(self, *words: str) -> str:
        """Consume one of ``words`` (case-insensitive); return it in lower case."""
        token = self.next(" or ".join(repr(w) for w in words))
        if token.text.lower() not in {w.lower() for w in words}:
            raise self.error("unexpected token", " or ".join(repr(w) for w in words), token)
        return token.text.lower()

    def accept(self, *words: str) -> str | None:
        """Consume the next token if it is one of ``words``; return it in lower case."""
        if self.peek_keyword(*words):
            return self.next().text.lower()
        return None

    def number(self, what: str = "a number") -> float:
        token = self.next(what)
        return parse_number(token.text, self, token, what)

    def numbers(self, count: int, what: str = "a number") -> list[float]:
        return [self.number(what) for _ in range(count)]

    def integer(
        self, what: str = "an integer", low: int | None = None, high: int | None = None
    ) -> int:
        token = self.next(what)
        if not is_integer(token.text):
            raise self.error("bad integer", what, token)
        # Python refuses to convert integers of thousands of digits; no count needs 19.
        value = int(token.text) if len(token.text) <= 19 else None
        if (
            value is None
            or (low is not None and value < low)
            or (high is not None and value > high)
        ):
            lowest = "-inf" if low is None else str(low)
            highest = "inf" if high is None else str(high)
            raise self.error("integer out of range", f"{what} in [{lowest}, {highest}]", token)
        return value

    def count(self, what: str, item_tokens: int = 1) -> int:
        """A non-negative count that the rest of the file could hold (``item_tokens`` each),
        so a huge count in a header never makes a reader allocate for it."""
        token = self.peek()
        value = self.integer(what, 0)
        remaining = len(self.tokens) - self.position
        if value > remaining // max(item_tokens, 1):
            raise self.error(
                f"the file ends before its {value} {what.removeprefix('the number of ')} are given",
                f"at most {remaining // max(item_tokens, 1)} for what follows",
                token,
            )
        return value


def parse_number(text: str, stream: TokenStream, token: Token, what: str = "a number") -> float:
    """A finite decimal number (no NaN, infinity, hex or underscores)."""
    if not is_number(text):
        raise stream.error("bad number", what, token)
    value = float(text)
    if not math.isfinite(value):
        raise stream.error("number out of range", what, token)
    return value
