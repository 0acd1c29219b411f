"""How the renderer starts Debian's Chromium: never a downloaded build, no sandbox (root in
a container), no background traffic, and WebGL in software by Mesa's llvmpipe through ANGLE
(1.5-3x faster here than SwiftShader, which ``--disable-gpu`` falls back to)."""

from __future__ import annotations

import os
from enum import StrEnum
from pathlib import Path

CHROMIUM = Path(os.environ.get("VIZMO_CHROMIUM", "/usr/bin/chromium"))
BASE_ARGS = [
    "--no-sandbox",
    "--disable-background-networking",
    "--disable-component-update",
    "--no-first-run",
]


class Backend(StrEnum):
    """Where WebGL draws without a GPU."""

    LLVMPIPE = "llvmpipe"
    SWIFTSHADER = "swiftshader"


GL_ARGS = {
    Backend.LLVMPIPE: ["--use-gl=angle", "--use-angle=gl-egl", "--ignore-gpu-blocklist"],
    Backend.SWIFTSHADER: ["--disable-gpu"],
}


def chromium_args(backend: Backend, marker: str) -> list[str]:
    """The command-line flags; ``marker`` is a flag Chromium ignores that names this
    renderer's processes (so that they can be found, and a test can kill them)."""
    return [*BASE_ARGS, *GL_ARGS[backend], f"--vizmo-renderer={marker}"]
