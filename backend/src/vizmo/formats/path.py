"""Paths (``.path``, formats.md 1.6): a version line, one line skipped, a count N, N lines.

- ``Path Version 2012``: cfg lines with a robot index. Several robots' frames are
  interleaved: every robot's frame 0 (in robot order), then every robot's frame 1, ...;
  N counts lines, and each robot's lines in order are its frames. The second line holds the
  number of robots (PMPL writes 1).
- ``Path Version 20001125``: cfg lines without a robot index (legacy units). PMPL went on
  writing this version line over indexed cfgs, so the content decides (see
  :func:`vizmo.formats.cfg.detect_indexed`); such a file reads as a 2012 path.
- ``Path Version 20001022``: per-link poses; the second line holds the link count B, and
  each of the N lines ``x y z rx ry rz`` for every link, angles in the legacy unit (turns,
  [0, 1) x 360 degrees). They are kept as :attr:`Path.link_poses`, angles in radians.

Vizmo's own addition, the paths of moving obstacles (design.md: "give an obstacle its own
path and play it with the robot's"): after the N lines, a section per obstacle,
``#VIZMO_OBSTACLE k T`` and then T lines of obstacle k's DOF values (k counts the obstacles
of the environment, as the collision world's ``obstacle/k`` names do; angles in units of pi,
as in 2012 cfgs, whatever the version). PMPL reads N lines and never gets there; other
readers skip the directive as a comment.

Units of cfg values: see :mod:`vizmo.formats.cfg`.
"""

from __future__ import annotations

import os
from collections.abc import Sequence

import numpy as np

from vizmo.errors import FormatError
from vizmo.formats.cfg import (
    CfgLineReader,
    CfgUnits,
    angle_factor,
    detect_indexed,
    format_cfgs,
    group_by_robot,
    interleave,
    number_rows,
    token_error,
    token_lines,
)
from vizmo.formats.numbers import unscale
from vizmo.formats.roadmap import comment_lines
from vizmo.formats.textio import read_text, write_text_atomic
from vizmo.formats.tokens import Token, is_integer
from vizmo.model import Environment, Path, PathVariant
from vizmo.model.arrays import FloatArray
from vizmo.model.dofs import dof_layout

MAGIC = "VIZMO_PATH_FILE"
OBSTACLE = "#VIZMO_OBSTACLE"
_POSE = 6
_TURN = angle_factor(indexed=False)


def _variant(header: list[Token], file: str | None) -> PathVariant:
    words = [t.text for t in header]
    lowered = [w.lower() for w in words]
    if "version" in lowered:
        at = lowered.index("version") + 1
        if at < len(words) and words[at] in set(PathVariant):
            return PathVariant(words[at])
    raise token_error(
        header[-1] if "version" in lowered else header[0],
        "unknown path file version",
        f"'{MAGIC} Path Version 2012|20001125|20001022'",
        file,
        found=" ".join(words),
    )


def _single_integer(line: list[Token], what: str, file: str | None, high: int) -> int:
    token = line[0]
    if len(line) != 1 or not is_integer(token.text) or len(token.text) > 12:
        raise token_error(line[-1] if len(line) > 1 else token, "bad " + what, what, file)
    value = int(token.text)
    if not 0 <= value <= high:
        raise token_error(token, what + " out of range", f"{what} in [0, {high}]", file)
    return value


def _link_poses(lines: list[list[Token]], links: int, file: str | None) -> np.ndarray:
    what = f"link pose values ({links} links x {_POSE})"
    poses = number_rows(lines, links * _POSE, what, file).reshape(len(lines), links, _POSE)
    poses[..., 3:] *= _TURN
    return poses


def obstacle_units(environment: Environment | None, obstacle: int) -> CfgUnits:
    """The units of moving obstacle ``obstacle``'s DOFs (unknown without an environment);
    a ValueError if the environment has no such moving obstacle."""
    if environment is None:
        return CfgUnits()
    obstacles = environment.obstacles
    if not 0 <= obstacle < len(obstacles) or not obstacles[obstacle].moving:
        raise ValueError(f"obstacle {obstacle} is not a moving obstacle of the environment")
    return CfgUnits(dof_layout(obstacles[obstacle], environment.boundary))


def _obstacle_paths(
    lines: list[list[Token]], environment: Environment | None, file: str | None
) -> dict[int, FloatArray]:
    """The ``#VIZMO_OBSTACLE k T`` sections among the lines after the frames (other lines
    there are skipped, as before the sections existed)."""
    out: dict[int, FloatArray] = {}
    at = 0
    while at < len(lines):
        line = lines[at]
        at += 1
        if line[0].text != OBSTACLE:
            continue
        what = f"'{OBSTACLE} obstacle frames'"
        if len(line) != 3 or not all(t.text.isdigit() and len(t.text) < 10 for t in line[1:]):
            raise token_error(line[min(len(line) - 1, 1)], "bad obstacle path header", what, file)
        obstacle, count = int(line[1].text), int(line[2].text)
        if obstacle in out:
            raise token_error(line[1], "a second path for one obstacle", "another obstacle", file)
        if count > len(lines) - at:
            raise token_error(
                line[2], "obstacle frame count out of range", f"at most {len(lines) - at}", file
            )
        try:
            units = obstacle_units(environment, obstacle)
        except ValueError as error:
            raise token_error(line[1], str(error), "a moving obstacle's index", file) from None
        body = lines[at : at + count]
        at += count
        known = units.dofs(0)
        if known == 0:
            raise token_error(line[1], "the obstacle has no DOFs", "a moving obstacle's", file)
        width = known if known is not None else len(body[0]) if body else 0
        rows = number_rows(body, width, f"obstacle {obstacle} DOF values", file)
        out[obstacle] = units.to_model(rows.reshape(count, width), 0, indexed=True)
    return out


def loads(text: str, file: str | None = None, environment: Environment | None = None) -> Path:
    lines = token_lines(text, (OBSTACLE,))
    if len(lines) < 3:
        raise FormatError(
            "path file too short",
            file=file,
            line=max(text.count("\n"), 1),
            expected="a version line, a line, and a frame count",
            found="end of file",
        )
    variant = _variant(lines[0], file)
    count = _single_integer(lines[2], "frame count", file, len(lines) - 3)
    body = lines[3 : 3 + count]
    obstacles = _obstacle_paths(lines[3 + count :], environment, file)
    if variant is PathVariant.V20001022:
        links = _single_integer(lines[1], "link count", file, len(text))
        if links == 0 and count:
            raise token_error(lines[1][0], "no links", "a link count of 1 or more", file)
        poses = _link_poses(body, links, file)
        return Path(link_poses=poses, obstacles=obstacles, variant=variant)
    units = CfgUnits(environment)
    indexed = variant is PathVariant.V2012 or detect_indexed(body, units)
    reader = CfgLineReader(units, indexed, file)
    cfgs = [reader.parse(line) for line in body]
    return Path(
        configs=group_by_robot(cfgs, units, indexed),
        obstacles=obstacles,
        variant=PathVariant.V2012 if indexed else PathVariant.V20001125,
    )


def read(path: str | os.PathLike[str], environment: Environment | None = None) -> Path:
    name = os.fspath(path)
    try:
        return loads(read_text(name), file=name, environment=environment)
    except FormatError as error:
        raise error.located(name) from None


def dumps(
    path: Path,
    environment: Environment | None = None,
    variant: PathVariant | None = None,
    comments: Sequence[str] = (),
) -> str:
    """The path as ``variant``: 2012 unless given (pass ``path.variant`` to write a file back
    in its own version), or 20001022 for a path that holds only per-link poses.

    ``comments``: lines of text written as ``# text`` after the frames, which reading skips
    (at the end, so that readers that take the first three lines by position, as PMPL's,
    still read the file)."""
    if variant is None:
        only_poses = path.link_poses is not None and not path.configs
        variant = PathVariant.V20001022 if only_poses else PathVariant.V2012
    if variant is PathVariant.V20001022:
        if path.link_poses is None:
            raise ValueError("version 20001022 stores per-link poses, and the path has none")
        poses = np.array(path.link_poses, dtype=np.float64)
        poses[..., 3:] = unscale(poses[..., 3:], _TURN)
        second = str(poses.shape[1])
        rows = format_cfgs(poses.reshape(len(poses), poses.shape[1] * _POSE), None)
    else:
        indexed = variant is PathVariant.V2012
        if not indexed and set(path.configs) - {0}:
            raise ValueError("version 20001125 has no robot index: only robot 0 can be written")
        if path.link_poses is not None and not path.configs:
            raise ValueError("the path holds per-link poses only: write it as version 20001022")
        second = str(max(len(path.configs), 1))
        rows = interleave(path.configs, CfgUnits(environment), indexed)
    lines = [f"{MAGIC}   Path Version {variant.value}", second, str(len(rows)), *rows]
    for obstacle, configs in sorted(path.obstacles.items()):
        values = obstacle_units(environment, obstacle).to_file(configs, 0, indexed=True)
        lines += [f"{OBSTACLE} {obstacle} {len(configs)}", *format_cfgs(values, None)]
    lines += comment_lines(comments)
    return "".join(line + "\n" for line in lines)


def write(
    path: Path,
    target: str | os.PathLike[str],
    environment: Environment | None = None,
    variant: PathVariant | None = None,
    comments: Sequence[str] = (),
) -> None:
    write_text_atomic(target, dumps(path, environment, variant, comments))
