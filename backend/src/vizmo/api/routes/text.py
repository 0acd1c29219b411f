"""Checking the text of a workspace file before it is saved: the text editor sends what the
user typed, and gets back the reader's error with its line, or the counts ``vizmo info``
would print for the file. A parse error is an answer (ok false), not a refusal: the editor
marks it on its line while the user types.

The text is read as if it were saved at its path: roadmaps, paths and queries are read in
the layout of an environment of the workspace; an environment's meshes are loaded from the
workspace's files next to that path (those the saved environment already loaded are reused,
so checking an environment costs its parse while the user types)."""

from __future__ import annotations

from typing import Annotated, Any

from fastapi import APIRouter, Depends
from pydantic import BaseModel, Field

from vizmo.api import workspace_files as loaded
from vizmo.api.auth import ViewerDep
from vizmo.api.problems import ApiError
from vizmo.api.services import Services, get_services
from vizmo.errors import FormatError
from vizmo.formats import env as env_format
from vizmo.formats import ompl_path, ompl_problem
from vizmo.formats import path as path_format
from vizmo.formats import query as query_format
from vizmo.formats import roadmap as roadmap_format
from vizmo.formats.registry import extension, is_ompl_path, kind_of
from vizmo.model import Environment, Mesh
from vizmo.store.names import workspace_path
from vizmo.summary import summarize

router = APIRouter(prefix="/workspaces/{workspace_id}", tags=["text"])
ServicesDep = Annotated[Services, Depends(get_services)]
FOUND_LIMIT = 60
"""Characters of the offending text quoted in an error message."""
LAID_OUT = (".map", ".cfgmap", ".path", ".query")
"""Extensions of the files read in the layout of an environment."""
TEXT_EXTENSIONS = (".env", ".robot", ".cfg", *LAID_OUT)


class CheckTextRequest(BaseModel):
    path: str = Field(description="the file the text is for; its extension picks the reader")
    text: str = Field(description="the file's text as it would be saved")
    env: str | None = Field(
        default=None,
        description="the environment (or problem) file whose layout a roadmap, path or query "
        "is read in; without one the reader infers it from the text",
    )


class TextError(BaseModel):
    line: int | None = Field(description="1-based line of the text, None for the whole text")
    column: int | None = Field(description="1-based column on that line, when the reader knows")
    message: str = Field(description="what is wrong, and what was expected there")


class CheckTextResponse(BaseModel):
    ok: bool = Field(description="the text reads without error")
    errors: list[TextError]
    summary: dict[str, Any] | None = Field(
        description="what `vizmo info` says of the text (kind and counts), None if it failed"
    )


def _described(error: FormatError) -> str:
    """The error's message with what was expected and found, without its file and line
    (the editor shows those by marking the line)."""
    text = error.message
    if error.expected is not None:
        text += f": expected {error.expected}"
        if error.found is not None:
            found = repr(error.found)
            if len(found) > FOUND_LIMIT:
                found = found[: FOUND_LIMIT - 3] + "..."
            text += f", found {found}"
    return text


def _saved_meshes(services: Services, found: loaded.Checkout, name: str) -> dict[str, Mesh]:
    """The meshes of the environment saved at ``name``, if it is saved and loads."""
    if name not in found.heads:
        return {}
    try:
        return dict(loaded.environment(services, found, name).environment.meshes)
    except (FormatError, ApiError):
        return {}


def _environment_text(
    services: Services, found: loaded.Checkout, name: str, text: str, local: str
) -> Environment:
    folder = str((found.folder / name).parent)
    if extension(name) == ".robot":
        environment = env_format.loads_robot(text, file=local, folder=folder)
    else:
        environment = env_format.loads(text, file=local, folder=folder)
    wanted = set(env_format.mesh_names(environment))
    saved = _saved_meshes(services, found, name)
    environment.meshes.update({mesh: saved[mesh] for mesh in wanted & saved.keys()})
    loaded.contained_geometry(environment, found.folder)
    return environment


def _parse(
    services: Services,
    found: loaded.Checkout,
    name: str,
    text: str,
    environment: Environment | None,
) -> object:
    """The model of ``text`` read as the file ``name`` of the checkout."""
    # The reader gets the path the file would have in the checkout, so that what it resolves
    # next to the file (a map's environment, a problem's meshes) is the workspace's.
    local = str(found.folder / name)
    ext = extension(name)
    if ext in (".env", ".robot"):
        return _environment_text(services, found, name, text, local)
    if ext == ".cfg":
        return ompl_problem.loads(text, file=local)
    if ext == ".path":
        if is_ompl_path(text):
            return ompl_path.loads(text, file=local)
        return path_format.loads(text, file=local, environment=environment)
    if ext == ".query":
        return query_format.loads(text, file=local, environment=environment)
    return roadmap_format.loads(text, file=local, environment=environment)


@router.post("/check-text", summary="Read a file's text as it would be saved: errors or counts")
def check_text(
    body: CheckTextRequest, access: ViewerDep, services: ServicesDep
) -> CheckTextResponse:
    name = workspace_path(body.path)
    ext = extension(name)
    if ext not in TEXT_EXTENSIONS:
        raise ApiError(
            422,
            "invalid",
            f"{name}: a {kind_of(name).value} file has no text reader (text is checked in "
            f"{', '.join(TEXT_EXTENSIONS)} files)",
            file=name,
        )
    found = loaded.checkout(services, access.workspace.id)
    # Outside the try: an environment that does not load is a refusal (422 naming its file
    # and line), not an error of the text.
    environment = None
    if body.env is not None and ext in LAID_OUT:
        environment = loaded.environment(services, found, body.env).environment
    try:
        model = _parse(services, found, name, body.text, environment)
    except FormatError as error:
        message = found.relative(_described(error))
        problem = TextError(line=error.line, column=error.column, message=message)
        return CheckTextResponse(ok=False, errors=[problem], summary=None)
    return CheckTextResponse(ok=True, errors=[], summary=summarize(model))
