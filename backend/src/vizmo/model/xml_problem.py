"""PMPL/Vizmo XML problem files: an environment, its robots, queries and the planner runs."""

from __future__ import annotations

from enum import StrEnum

from pydantic import Field

from vizmo.model.arrays import DomainModel
from vizmo.model.environment import Environment
from vizmo.model.sequences import QuerySet


class XmlStyle(StrEnum):
    """Which program's element layout a problem file uses (formats.md 1.2 and 1.8)."""

    VIZMO = "vizmo"  # <Input><Environment/><Query/></Input><MPProblem>...<Solver/>
    OPENPPL = "openppl"  # <Problem><Environment/><Robot/><Task/></Problem><Library>...<Solver/>


class Solver(DomainModel):
    """One ``<Solver>``: the strategy to run, its random seed and its output file stem."""

    strategy: str
    """``mpStrategyLabel``: the label of an MPStrategy of the library."""
    seed: int | None = None
    base_filename: str | None = None
    extra: dict[str, str] = Field(default_factory=dict)
    """The element's other attributes in file order (e.g. ``vizmoDebug``), passed through."""


class XmlProblem(DomainModel):
    """A problem file read whole: obstacles and robots in one environment, the queries, and
    the solvers. Robots declared by ``<Robot>`` elements carry their ``label`` and come
    first in ``environment.multibodies``; the ``.env``'s multibodies follow in file order."""

    compare_exclude = frozenset({"folder", "style"})

    environment: Environment
    queries: QuerySet = Field(default_factory=QuerySet)
    solvers: list[Solver] = Field(default_factory=list)
    style: XmlStyle = XmlStyle.VIZMO
    folder: str | None = Field(default=None, exclude=True)
    """The XML file's folder: where the names it gives resolve."""
