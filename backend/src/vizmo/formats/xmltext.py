"""Parsing XML files safely: no DTDs, no entities, no network, errors with their line."""

from __future__ import annotations

import re
from typing import Any

from lxml import etree

from vizmo.errors import FormatError

_DECLARATION = re.compile(r"^\s*<\?xml[^>]*\?>")


def _parser() -> Any:
    return etree.XMLParser(
        resolve_entities=False,
        no_network=True,
        load_dtd=False,
        dtd_validation=False,
        huge_tree=False,
        remove_comments=True,
        remove_pis=True,
    )


def parse_xml(text: str, file: str | None) -> Any:
    """The root element of an XML document. A document with a DOCTYPE or an entity
    declaration is refused outright, so no entity is ever expanded."""
    for marker in ("<!DOCTYPE", "<!ENTITY"):
        at = text.find(marker)
        if at >= 0:
            raise FormatError(
                "DTDs and entities are not allowed",
                file=file,
                line=text.count("\n", 0, at) + 1,
                expected="XML without a DOCTYPE",
                found=marker,
            )
    try:
        # lxml refuses str input that declares an encoding; the text is decoded already.
        return etree.fromstring(_DECLARATION.sub("", text, count=1), _parser())
    except etree.XMLSyntaxError as error:
        line = error.position[0] if error.position else None
        raise FormatError(
            "bad XML", file=file, line=line, expected="well-formed XML", found=str(error.msg)
        ) from None
    except ValueError as error:
        raise FormatError("bad XML", file=file, expected="XML text", found=str(error)) from None


def local_name(element: Any) -> str:
    """An element's tag without its namespace ('' for comments and the like)."""
    tag = element.tag
    return tag.rsplit("}", 1)[-1] if isinstance(tag, str) else ""
