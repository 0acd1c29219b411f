"""``vizmo remote``: the service from the command line, through :class:`VizmoClient`.

``vizmo remote login URL --user NAME`` creates an API token and keeps the URL and the token in
``~/.config/vizmo/remote.json`` (mode 0600; ``VIZMO_REMOTE_CONFIG`` names another file);
``VIZMO_URL`` and ``VIZMO_TOKEN`` override them. Every command prints JSON on stdout (a
download without ``-o`` prints the file); a refusal prints one line on stderr and exits 2.
A workspace is named by its id or by its name.
"""

from __future__ import annotations

import argparse
import getpass
import json
import os
import socket
import sys
from collections.abc import Callable
from functools import wraps
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

if TYPE_CHECKING:  # imported when a command runs: `vizmo` starts without them
    from vizmo.client import Job, VizmoClient

EXIT_BAD_INPUT = 2
EXIT_INTERRUPTED = 130
CONFIG_MODE = 0o600
PROGRESS_WIDTH = 64
"""Characters of the progress line (padded, so a shorter line covers a longer one)."""
P = TypeVar("P", bound=argparse.ArgumentParser)
Command = Callable[[argparse.Namespace], int]


class RemoteError(Exception):
    """A failure to report in one line (exit 2)."""


def config_path() -> Path:
    """Where ``login`` keeps the URL and token: ``VIZMO_REMOTE_CONFIG`` or
    ``~/.config/vizmo/remote.json``."""
    named = os.environ.get("VIZMO_REMOTE_CONFIG")
    return Path(named) if named else Path.home() / ".config" / "vizmo" / "remote.json"


def read_config() -> dict[str, Any]:
    path = config_path()
    try:
        found = json.loads(path.read_text())
    except FileNotFoundError:
        return {}
    except ValueError as error:
        raise RemoteError(f"{path}: not a vizmo remote configuration ({error})") from None
    if not isinstance(found, dict):
        raise RemoteError(f"{path}: not a vizmo remote configuration")
    return found


def write_config(settings: dict[str, Any]) -> Path:
    """Write the configuration readable by its owner alone (the token is a secret): into a
    new file of mode 0600, then moved over the old one."""
    path = config_path()
    path.parent.mkdir(parents=True, exist_ok=True, mode=0o700)
    fresh = path.with_name(f".{path.name}.{os.getpid()}")
    descriptor = os.open(fresh, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, CONFIG_MODE)
    try:
        with os.fdopen(descriptor, "w") as out:
            out.write(json.dumps(settings, indent=2) + "\n")
        os.chmod(fresh, CONFIG_MODE)
        os.replace(fresh, path)
    except BaseException:
        fresh.unlink(missing_ok=True)
        raise
    return path


def connect(url: str, token: str | None) -> VizmoClient:
    """The client the commands use (tests replace this to talk to an app in-process)."""
    from vizmo.client import VizmoClient

    return VizmoClient(url, token)


def _client() -> VizmoClient:
    """The client of the service named by the environment or the configuration."""
    from vizmo.client.client import service_root

    settings = read_config()
    url = os.environ.get("VIZMO_URL") or settings.get("url")
    if not isinstance(url, str) or not url:
        raise RemoteError(
            "not logged in: run `vizmo remote login URL --user NAME` "
            "(or set VIZMO_URL and VIZMO_TOKEN)"
        )
    token = os.environ.get("VIZMO_TOKEN")
    kept = settings.get("url")
    if not token and isinstance(kept, str) and service_root(kept) == service_root(url):
        token = settings.get("token")  # the kept token goes to the service it is of alone
    if not isinstance(token, str) or not token:
        raise RemoteError(f"no API token for {url}: run `vizmo remote login {url} --user NAME`")
    return connect(url, token)


def _print(value: Any) -> None:
    """Print a model, a list of models or plain data as one line of JSON."""
    from pydantic import BaseModel

    def plain(item: Any) -> Any:
        if isinstance(item, BaseModel):
            return item.model_dump(mode="json", by_alias=True)
        return item

    document = [plain(item) for item in value] if isinstance(value, list) else plain(value)
    print(json.dumps(document))


def _workspace(client: VizmoClient, given: str) -> str:
    """The id of the workspace named by id or by name."""
    known = client.workspaces()
    if any(workspace.id == given for workspace in known):
        return given
    named = [workspace.id for workspace in known if workspace.name == given]
    if len(named) > 1:
        raise RemoteError(f"{len(named)} workspaces are named {given!r}: give an id")
    if not named:
        raise RemoteError(f"no workspace {given!r} (by id or name) among yours")
    return named[0]


def _reported(command: Command) -> Command:
    """Run a command; report a refusal or an unreachable service in one line, exit 2."""

    @wraps(command)
    def run(args: argparse.Namespace) -> int:
        import httpx2

        from vizmo.client import ApiError, JobTimeoutError, StaleRevision

        try:
            return command(args)
        except StaleRevision as error:
            message = (
                f"{error.path or 'the file'} was saved meanwhile: revision "
                f"{error.current_revision} is the newest (download it, merge, and save with "
                f"--base {error.current_revision})"
            )
        except (ApiError, RemoteError, JobTimeoutError, ValueError) as error:
            message = str(error)
        except httpx2.TransportError as error:
            try:
                url = str(error.request.url)
            except RuntimeError:  # the error carries no request
                url = "the service"
            message = f"cannot reach {url}: {error}"
        except OSError as error:
            message = f"{error.filename or 'vizmo'}: {error.strerror or error}"
        print("vizmo remote: " + " ".join(message.split()), file=sys.stderr)
        return EXIT_BAD_INPUT

    return run


# -- the commands


def _login(args: argparse.Namespace) -> int:
    password = os.environ.get("VIZMO_PASSWORD")
    if password is None:
        password = getpass.getpass(f"password of {args.user} at {args.url}: ")
    with connect(args.url, None) as client:
        created = client.login(args.user, password, token_name=args.token_name)
        url = client.base_url
    path = write_config({"url": url, "user": args.user, "token": created.token})
    token = created.model_dump(mode="json", exclude={"token"})
    _print({"url": url, "user": args.user, "token": token, "config": str(path)})
    return 0


def _workspaces(_args: argparse.Namespace) -> int:
    with _client() as client:
        _print(client.workspaces())
    return 0


def _create_workspace(args: argparse.Namespace) -> int:
    with _client() as client:
        _print(client.create_workspace(args.name, args.description))
    return 0


def _files(args: argparse.Namespace) -> int:
    with _client() as client:
        _print(client.files(_workspace(client, args.workspace)))
    return 0


def _history(args: argparse.Namespace) -> int:
    with _client() as client:
        _print(client.history(_workspace(client, args.workspace), args.path))
    return 0


def _upload(args: argparse.Namespace) -> int:
    paths = [Path(name) for name in args.files]
    for path in paths:
        if not path.exists():
            raise RemoteError(f"{path}: no such file or folder")
    with _client() as client:
        workspace = _workspace(client, args.workspace)
        _print(client.upload(workspace, paths, args.folder, message=args.message))
    return 0


def _head(client: VizmoClient, workspace: str, path: str) -> int:
    """The newest revision of a file (a deleting one counts), 0 if it never existed."""
    from vizmo.client import ApiError

    try:
        return client.history(workspace, path)[0].revision
    except ApiError as error:
        if error.status == 404:
            return 0
        raise


def _save(args: argparse.Namespace) -> int:
    content = sys.stdin.buffer.read() if args.file == "-" else Path(args.file).read_bytes()
    with _client() as client:
        workspace = _workspace(client, args.workspace)
        base = args.base if args.base is not None else _head(client, workspace, args.path)
        saved = client.save(workspace, args.path, content, base_revision=base, message=args.message)
        _print(saved)
    return 0


def _download(args: argparse.Namespace) -> int:
    with _client() as client:
        workspace = _workspace(client, args.workspace)
        content = client.download(workspace, args.path, args.revision)
    if args.output is None:
        sys.stdout.buffer.write(content)
        sys.stdout.buffer.flush()
        return 0
    Path(args.output).write_bytes(content)
    _print(
        {"path": args.path, "revision": args.revision, "output": args.output, "size": len(content)}
    )
    return 0


def _planners(_args: argparse.Namespace) -> int:
    with _client() as client:
        _print(client.planners())
    return 0


def parameter(text: str) -> tuple[str, str]:
    """``NAME=VALUE``; the service reads the value as the type the parameter's schema says
    (number, integer, boolean as true/false/1/0, or a choice)."""
    name, sign, value = text.partition("=")
    if not sign or not name.strip():
        raise argparse.ArgumentTypeError(f"expected NAME=VALUE, got {text!r}")
    return name.strip(), value.strip()


def progress_line(job: Job) -> str:
    """A job's state and counts on one line: its progress while it runs, its result's
    statistics once it succeeded."""
    from vizmo.jobs.records import BenchmarkOutcome

    done, now = job.result, job.progress
    if isinstance(done, BenchmarkOutcome):
        counts = f"runs {done.runs}  errors {done.errors}  took {done.duration:.1f} s"
    elif done is not None:
        counts = f"nodes {done.nodes}  edges {done.edges}  planned {done.time:.1f} s"
    elif now is not None and now.runs_total:
        counts = f"runs {now.runs_done}/{now.runs_total}  elapsed {now.elapsed:.1f} s"
    elif now is not None:
        counts = f"nodes {now.nodes}  edges {now.edges}  elapsed {now.elapsed:.1f} s"
    else:
        counts = ""
    return f"{job.state.value:<9}  {counts}".rstrip()


def _show_progress(job: Job) -> None:
    sys.stderr.write("\r" + progress_line(job).ljust(PROGRESS_WIDTH))
    sys.stderr.flush()


def _waited(client: VizmoClient, workspace: str, job: Job, timeout: float | None) -> int:
    """Wait for a job with a progress line on stderr; print it when it ends (exit 2 unless
    it succeeded)."""
    try:
        ended = client.wait_job(workspace, job.id, on_progress=_show_progress, timeout=timeout)
    except KeyboardInterrupt:
        sys.stderr.write("\n")
        print(
            f"vizmo remote: stopped waiting; job {job.id} goes on "
            f"(vizmo remote job {workspace} {job.id} --wait)",
            file=sys.stderr,
        )
        return EXIT_INTERRUPTED
    except BaseException:
        sys.stderr.write("\n")
        raise
    sys.stderr.write("\n")
    _print(ended)
    if ended.state.value != "succeeded":
        reason = f": {ended.error}" if ended.error and ended.error != ended.state.value else ""
        print(f"vizmo remote: job {ended.id} {ended.state.value}{reason}", file=sys.stderr)
        return EXIT_BAD_INPUT
    return 0


def _plan(args: argparse.Namespace) -> int:
    fields: dict[str, Any] = {
        "planner": args.planner,
        "sampler": args.sampler,
        "params": dict(args.param),
        "sampler_params": dict(args.sampler_param),
        "seed": args.seed,
    }
    if args.time is not None:
        fields["time_limit"] = args.time
    if args.every_query:
        fields["query"] = None
    from vizmo.client import PlanRequest

    request = PlanRequest.model_construct(**fields)  # the service checks it
    with _client() as client:
        workspace = _workspace(client, args.workspace)
        job = client.start_job(
            workspace,
            args.env,
            args.query,
            request,
            map=args.map,
            out_map=args.out_map,
            out_path=args.out_path,
        )
        if not args.wait:
            _print(job)
            return 0
        return _waited(client, workspace, job, args.timeout)


def _job(args: argparse.Namespace) -> int:
    with _client() as client:
        workspace = _workspace(client, args.workspace)
        job = client.job(workspace, args.job_id)
        if not args.wait:
            _print(job)
            return 0
        return _waited(client, workspace, job, args.timeout)


def _jobs(args: argparse.Namespace) -> int:
    with _client() as client:
        _print(client.jobs(_workspace(client, args.workspace)))
    return 0


def _cancel(args: argparse.Namespace) -> int:
    with _client() as client:
        _print(client.cancel_job(_workspace(client, args.workspace), args.job_id))
    return 0


def _positive(text: str) -> float:
    value = float(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"must be more than 0, got {text}")
    return value


def register(commands: argparse._SubParsersAction[P]) -> None:
    """Add ``vizmo remote`` and its commands to the ``vizmo`` parser's subcommands."""
    remote = commands.add_parser("remote", help="use a Vizmo Web service (workspaces, jobs)")
    remote.description = (
        "Use a Vizmo Web service. `vizmo remote login URL --user NAME` keeps the URL and a new "
        "API token in ~/.config/vizmo/remote.json (mode 0600; VIZMO_REMOTE_CONFIG names another "
        "file); VIZMO_URL and VIZMO_TOKEN override them. Output is JSON on stdout; a refusal is "
        "one line on stderr and exit status 2. WORKSPACE is a workspace's id or name."
    )
    actions = remote.add_subparsers(
        dest="remote_command", metavar="COMMAND", required=True, parser_class=type(remote)
    )

    def add(name: str, run: Command, summary: str) -> argparse.ArgumentParser:
        parser = actions.add_parser(name, help=summary, description=summary)
        parser.set_defaults(run=_reported(run))
        return parser

    def waiting(parser: argparse.ArgumentParser) -> None:
        parser.add_argument(
            "--wait", action="store_true", help="show progress on stderr until the job ends"
        )
        parser.add_argument(
            "--timeout", type=_positive, metavar="S", help="give up waiting after S seconds"
        )

    login = add("login", _login, "log in; keep the URL and a new API token")
    login.add_argument("url", metavar="URL", help="e.g. http://127.0.0.1:8000")
    login.add_argument("--user", required=True, metavar="NAME")
    default_name = f"vizmo remote on {socket.gethostname()}"
    login.add_argument("--token-name", default=default_name, metavar="NAME")

    add("workspaces", _workspaces, "your workspaces")
    create = add("create-workspace", _create_workspace, "create a workspace")
    create.add_argument("name", metavar="NAME")
    create.add_argument("--description", default="")

    files = add("files", _files, "the files of a workspace at their newest revision")
    files.add_argument("workspace", metavar="WORKSPACE")

    history = add("history", _history, "every revision of a file, newest first")
    history.add_argument("workspace", metavar="WORKSPACE")
    history.add_argument("path", metavar="PATH")

    upload = add("upload", _upload, "upload files; a folder uploads every file under it")
    upload.add_argument("workspace", metavar="WORKSPACE")
    upload.add_argument("files", nargs="+", metavar="FILE")
    upload.add_argument("--folder", default="", help="put them in this folder of the workspace")
    upload.add_argument("--message", default="")

    save = add("save", _save, "save a file's new content as its next revision")
    save.add_argument("workspace", metavar="WORKSPACE")
    save.add_argument("path", metavar="PATH", help="the file in the workspace")
    save.add_argument("file", metavar="FILE", help="the new content (- for stdin)")
    save.add_argument("--message", required=True, metavar="M")
    save.add_argument(
        "--base",
        type=int,
        metavar="N",
        help="the revision the new content is based on (default: the newest); if another "
        "is newer, nothing is saved and the exit status is 2",
    )

    download = add("download", _download, "a file's content (newest, or at --revision)")
    download.add_argument("workspace", metavar="WORKSPACE")
    download.add_argument("path", metavar="PATH")
    download.add_argument("--revision", type=int, metavar="N")
    download.add_argument(
        "-o", "--output", metavar="FILE", help="write it here (default: to stdout)"
    )

    add("planners", _planners, "the planners and samplers, with their parameters")

    plan = add("plan", _plan, "start a planner job")
    plan.add_argument("workspace", metavar="WORKSPACE")
    plan.add_argument("--env", required=True, metavar="FILE", help="the environment file")
    plan.add_argument("--query", metavar="FILE", help="the query file")
    plan.add_argument("--planner", required=True, metavar="NAME", help="e.g. PRM, RRTConnect")
    plan.add_argument("--sampler", metavar="NAME", help="a valid-state sampler (default uniform)")
    plan.add_argument("--seed", type=int, metavar="N")
    plan.add_argument("--time", type=_positive, metavar="S", help="seconds for the run")
    plan.add_argument(
        "--param",
        type=parameter,
        action="append",
        default=[],
        metavar="K=V",
        help="a planner parameter (repeat for more)",
    )
    plan.add_argument("--sampler-param", type=parameter, action="append", default=[], metavar="K=V")
    plan.add_argument("--every-query", action="store_true", help="solve every query on one roadmap")
    plan.add_argument("--map", metavar="FILE", help="a roadmap to start from")
    plan.add_argument("--out-map", metavar="PATH", help="where to save the roadmap")
    plan.add_argument("--out-path", metavar="PATH", help="where to save the path")
    waiting(plan)

    job = add("job", _job, "a job: its state, progress and result")
    job.add_argument("workspace", metavar="WORKSPACE")
    job.add_argument("job_id", metavar="JOB_ID")
    waiting(job)

    jobs = add("jobs", _jobs, "the jobs of a workspace")
    jobs.add_argument("workspace", metavar="WORKSPACE")

    cancel = add("cancel", _cancel, "cancel a job")
    cancel.add_argument("workspace", metavar="WORKSPACE")
    cancel.add_argument("job_id", metavar="JOB_ID")
