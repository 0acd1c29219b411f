"""Configuration lines (formats.md 1.3), shared by queries, paths and roadmaps.

A line is ``robotIndex dof...`` (2012 on) or the DOFs alone (legacy). Files give angles as
fractions of pi on indexed lines and as fractions of a full turn ([0, 1) x 360 degrees) on
legacy lines; the model keeps radians. Which DOFs are angles comes from the robots' DOF
layouts (an environment, one layout for every robot, or one layout per robot). Without any,
no DOF is known to be an angle: values are read unconverted and written back unconverted, so
a file read without an environment is written back with the same numbers.

Lines are written as PMPL writes them (index width 4, values ``%.17e``); values are first
passed through :func:`vizmo.formats.numbers.unscale`, so read -> write -> read is exact.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from vizmo.errors import FormatError
from vizmo.formats.numbers import PI, unscale
from vizmo.formats.tokens import Token, is_integer, is_number, tokenize
from vizmo.model import DofLayout, Environment, robot_layouts
from vizmo.model.arrays import FloatArray

LayoutSource = Environment | DofLayout | Sequence[DofLayout] | None
"""Where the DOF layouts come from: an environment (its robots in order), one layout that
every robot index shares, one layout per robot index, or nothing (no unit conversion)."""

MAX_ROBOT_INDEX = 1_000_000
"""Robot indices above this are treated as junk (no file has that many robots)."""
LARGEST = 1e300
"""Numbers of larger magnitude are refused as out of range: converting them could overflow."""


def in_range(value: float) -> bool:
    """Whether a file value is finite and at most :data:`LARGEST` in magnitude."""
    return abs(value) <= LARGEST


def angle_factor(indexed: bool) -> float:
    """Radians per file unit: pi on indexed lines, a full turn (2 pi) on legacy lines."""
    return PI if indexed else 2.0 * PI


class CfgUnits:
    """The DOF count and angular DOFs of each robot index, for converting file values."""

    def __init__(self, source: LayoutSource = None) -> None:
        self._shared = isinstance(source, DofLayout)
        if source is None:
            self._layouts: list[DofLayout] | None = None
        elif isinstance(source, Environment):
            self._layouts = robot_layouts(source)
        elif isinstance(source, DofLayout):
            self._layouts = [source]
        else:
            self._layouts = list(source)

    @property
    def known(self) -> bool:
        return self._layouts is not None

    @property
    def robot_count(self) -> int | None:
        """How many robots there are, when known (a shared layout fits any index)."""
        return None if self._layouts is None or self._shared else len(self._layouts)

    def layout(self, robot: int) -> DofLayout | None:
        if self._layouts is None or robot < 0:
            return None
        if self._shared:
            return self._layouts[0]
        return self._layouts[robot] if robot < len(self._layouts) else None

    def dofs(self, robot: int) -> int | None:
        layout = self.layout(robot)
        return None if layout is None else layout.size

    def has_robot(self, robot: int) -> bool:
        count = self.robot_count
        return robot >= 0 and (count is None or robot < count)

    def _angular(self, robot: int, width: int) -> npt.NDArray[np.bool_] | None:
        if self._layouts is None:
            return None
        layout = self.layout(robot)
        if layout is None:
            raise ValueError(f"robot {robot}: the environment has no such robot")
        if layout.size != width:
            raise ValueError(
                f"robot {robot}: configurations have {width} values, "
                f"the robot has {layout.size} DOFs"
            )
        return np.array(layout.angular, dtype=bool)

    def to_model(self, values: npt.ArrayLike, robot: int, indexed: bool) -> FloatArray:
        """(T, D) file values of one robot as model values (angles in radians)."""
        result = np.array(values, dtype=np.float64, ndmin=2)
        angular = self._angular(robot, result.shape[1]) if len(result) else None
        if angular is not None:
            result[:, angular] *= angle_factor(indexed)
        return result

    def to_file(self, values: npt.ArrayLike, robot: int, indexed: bool) -> FloatArray:
        """(T, D) model values of one robot as the file values that read back exactly."""
        result = np.array(values, dtype=np.float64, ndmin=2)
        angular = self._angular(robot, result.shape[1]) if len(result) else None
        if angular is not None and angular.any():
            result[:, angular] = unscale(result[:, angular], angle_factor(indexed))
        return result


def format_cfgs(values: npt.ArrayLike, robot: int | None) -> list[str]:
    """Cfg lines of (T, D) file values: ``%4d`` robot index (``None``: legacy, no index)
    then ``%.17e`` values, which read back as exactly the same doubles."""
    rows = np.array(values, dtype=np.float64, ndmin=2)
    template = " ".join(([] if robot is None else [f"{robot:4d}"]) + ["%.17e"] * rows.shape[1])
    return [template % tuple(row) for row in rows.tolist()]


def token_lines(text: str, directives: Sequence[str] = ()) -> list[list[Token]]:
    """The tokens of ``text`` grouped by line (lines without tokens left out)."""
    lines: list[list[Token]] = []
    for token in tokenize(text, directives):
        if lines and lines[-1][0].line == token.line:
            lines[-1].append(token)
        else:
            lines.append([token])
    return lines


def is_numeric_line(tokens: Sequence[Token]) -> bool:
    return all(is_number(t.text) for t in tokens)


def _robot_index(text: str) -> int | None:
    if not is_integer(text) or len(text) > 8:
        return None
    value = int(text)
    return value if 0 <= value <= MAX_ROBOT_INDEX else None


def detect_indexed(lines: Sequence[Sequence[Token]], units: CfgUnits) -> bool:
    """Whether cfg lines start with a robot index.

    With known DOF counts the first line's width decides (index plus the robot's DOFs, or
    robot 0's DOFs alone). Otherwise, every line's first token being an integer literal with
    values after it means an index; a legacy file whose first DOF is a whole number on every
    line reads as indexed unless the caller gives the DOF counts.
    """
    if not lines:
        return True
    if units.known:
        first = lines[0]
        robot = _robot_index(first[0].text)
        if robot is not None and units.dofs(robot) == len(first) - 1:
            return True
        if units.dofs(0) == len(first):
            return False
    return all(len(line) >= 2 and _robot_index(line[0].text) is not None for line in lines)


def token_error(
    token: Token, message: str, expected: str, file: str | None, found: str | None = None
) -> FormatError:
    return FormatError(
        message,
        file=file,
        line=token.line,
        column=token.column,
        expected=expected,
        found=token.text if found is None else found,
    )


def number_rows(
    lines: Sequence[Sequence[Token]], width: int, what: str, file: str | None
) -> FloatArray:
    """(T, width) numbers of lines that must each hold ``width`` decimal numbers; ``what``
    says what those are, for the error."""
    values: list[float] = []
    for line in lines:
        if len(line) != width:
            raise token_error(
                line[min(width, len(line) - 1)],
                f"wrong number of {what}",
                f"{width} {what}",
                file,
                found=f"{len(line)} values",
            )
        for token in line:
            if not is_number(token.text) or not in_range(float(token.text)):
                raise token_error(
                    token, "bad number", f"a decimal number of at most {LARGEST:g}", file
                )
            values.append(float(token.text))
    return np.array(values, dtype=np.float64).reshape(len(lines), width)


@dataclass(frozen=True, slots=True)
class CfgLine:
    robot: int
    values: list[float]
    line: int


@dataclass(slots=True)
class CfgLineReader:
    """Reads one cfg per line, holding each robot to one width: its DOF count when the
    layouts are known, else the width of its first line."""

    units: CfgUnits
    indexed: bool
    file: str | None = None
    widths: dict[int, int] = field(default_factory=dict)

    def parse(self, tokens: Sequence[Token]) -> CfgLine:
        """One line as a cfg; :class:`FormatError` at the first token that does not fit."""
        robot = 0
        values = list(tokens)
        if self.indexed:
            first = values.pop(0)
            index = _robot_index(first.text)
            if index is None:
                raise token_error(first, "bad robot index", "a robot index", self.file)
            if not self.units.has_robot(index):
                raise token_error(
                    first,
                    "no such robot",
                    f"a robot index below {self.units.robot_count}",
                    self.file,
                )
            robot = index
        numbers: list[float] = []
        for token in values:
            if not is_number(token.text):
                raise token_error(token, "bad number", "a configuration value", self.file)
            value = float(token.text)
            if not in_range(value):
                raise token_error(token, "number out of range", f"at most {LARGEST:g}", self.file)
            numbers.append(value)
        expected = self.units.dofs(robot)
        if expected is None and numbers:
            expected = self.widths.setdefault(robot, len(numbers))
        if len(numbers) != expected:
            width = expected or 1
            raise token_error(
                tokens[min(len(tokens) - 1, width + int(self.indexed))],
                "wrong number of configuration values",
                f"{width} values for robot {robot}",
                self.file,
                found=f"{len(numbers)} values",
            )
        return CfgLine(robot, numbers, tokens[0].line)


def group_by_robot(
    cfgs: Sequence[CfgLine], units: CfgUnits, indexed: bool
) -> dict[int, FloatArray]:
    """Each robot's cfgs in order, as (T, D) model values."""
    rows: dict[int, list[list[float]]] = {}
    for cfg in cfgs:
        rows.setdefault(cfg.robot, []).append(cfg.values)
    return {r: units.to_model(rows[r], r, indexed) for r in sorted(rows)}


def interleave(sequences: dict[int, FloatArray], units: CfgUnits, indexed: bool) -> list[str]:
    """Cfg lines of several robots' sequences, frame by frame: every robot's frame 0 (in
    robot order), then every robot's frame 1, ...; a robot whose sequence ended is skipped.
    Reading the lines back and grouping them by robot gives the sequences again."""
    lines: dict[int, list[str]] = {
        robot: format_cfgs(units.to_file(values, robot, indexed), robot if indexed else None)
        for robot, values in sorted(sequences.items())
        if len(values)
    }
    frames = max((len(v) for v in lines.values()), default=0)
    return [lines[r][t] for t in range(frames) for r in lines if t < len(lines[r])]
