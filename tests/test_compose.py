"""docker-compose.yml and the Dockerfile stay consistent with each other and with the app.

No Docker engine runs in the tests, so the structure is checked strictly instead: the services,
their health checks, volumes, dependencies, settings, and that the commands parse with the real
``vizmo`` command-line parser.
"""

from __future__ import annotations

import re
import shlex
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import pytest
import yaml
from sqlalchemy.engine import make_url

from vizmo import cli

ROOT = Path(__file__).resolve().parent.parent
COMPOSE = ROOT / "docker-compose.yml"
DOCKERFILE = ROOT / "Dockerfile"
SERVICES = {"postgres", "redis", "api", "worker"}
APP_SERVICES = ("api", "worker")
ENV_FROM_HOST = re.compile(r"^\$\{(?P<name>[A-Z_][A-Z0-9_]*):\?.+\}$")


def command_parses(argv: Sequence[str]) -> bool:
    """Whether ``vizmo`` would accept this command line (``argv[0]`` is the program)."""
    if not argv or argv[0] != "vizmo":
        return False
    try:
        cli.build_parser().parse_args(list(argv[1:]))
    except SystemExit:
        return False
    return True


def _compose() -> dict[str, Any]:
    document = yaml.safe_load(COMPOSE.read_text())
    assert isinstance(document, dict)
    return document


def _services() -> dict[str, dict[str, Any]]:
    services = _compose()["services"]
    assert isinstance(services, dict)
    return services


def _argv(command: str | list[str]) -> list[str]:
    """A compose command as argv: a string is split like a shell would."""
    return shlex.split(command) if isinstance(command, str) else [str(part) for part in command]


def _environment(service: dict[str, Any]) -> dict[str, str]:
    environment = service.get("environment", {})
    if isinstance(environment, list):  # the ["KEY=value", ...] form
        environment = dict(item.split("=", 1) for item in environment)
    return {str(key): str(value) for key, value in environment.items()}


def _named_volumes(service: dict[str, Any]) -> list[str]:
    """Named volumes a service mounts (not bind mounts, which start with . / or ~)."""
    names = []
    for volume in service.get("volumes", []):
        source = volume.get("source", "") if isinstance(volume, dict) else volume.split(":")[0]
        if source and not source.startswith((".", "/", "~")):
            names.append(source)
    return names


def test_exactly_the_four_services() -> None:
    assert set(_services()) == SERVICES


@pytest.mark.parametrize("name", sorted(SERVICES))
def test_every_service_has_a_health_check(name: str) -> None:
    healthcheck = _services()[name]["healthcheck"]
    test = healthcheck["test"]
    assert isinstance(test, list) and test[0] in {"CMD", "CMD-SHELL"} and len(test) > 1, test
    for key in ("interval", "timeout", "retries"):
        assert key in healthcheck, key
    if test[1:3] == ["python", "-c"]:  # inline Python must at least compile
        compile(test[3], f"{name} healthcheck", "exec")


def test_health_checks_ask_the_right_thing() -> None:
    services = _services()
    assert services["postgres"]["healthcheck"]["test"][1:] == [
        "pg_isready",
        "-U",
        "vizmo",
        "-d",
        "vizmo",
    ]
    assert services["redis"]["healthcheck"]["test"][1:] == ["redis-cli", "ping"]
    api_check = services["api"]["healthcheck"]["test"]
    assert api_check[1] == "python"  # the slim image has no curl
    assert "http://127.0.0.1:8000/api/v1/health" in api_check[-1]


def test_named_volumes_are_declared_and_used() -> None:
    declared = set(_compose()["volumes"])
    used = {volume for service in _services().values() for volume in _named_volumes(service)}
    assert used == declared == {"pgdata", "redisdata", "appdata"}
    services = _services()
    assert "pgdata:/var/lib/postgresql/data" in services["postgres"]["volumes"]
    assert "redisdata:/data" in services["redis"]["volumes"]
    assert services["redis"]["command"] == ["redis-server", "--appendonly", "yes"]
    for name in APP_SERVICES:
        assert "appdata:/data" in services[name]["volumes"]


def test_dependencies_exist_and_wait_for_health() -> None:
    services = _services()
    for name, service in services.items():
        depends_on = service.get("depends_on", {})
        assert isinstance(depends_on, dict), f"{name}: depends_on needs conditions"
        for target, condition in depends_on.items():
            assert target in services, f"{name} depends on unknown {target}"
            assert condition == {"condition": "service_healthy"}, (name, target)
    for name in APP_SERVICES:
        assert set(services[name]["depends_on"]) == {"postgres", "redis"}


def test_api_and_worker_share_image_and_settings() -> None:
    api, worker = (_services()[name] for name in APP_SERVICES)
    assert api["build"] == worker["build"] == "."
    assert api.get("image") == worker.get("image")
    assert _environment(api) == _environment(worker)
    assert set(_environment(api)) == {
        "VIZMO_DATABASE_URL",
        "VIZMO_JOBS",
        "VIZMO_REDIS_URL",
        "VIZMO_ADMIN_PASSWORD",
    }
    assert _environment(api)["VIZMO_JOBS"] == "celery"
    assert api["ports"] == ["8000:8000"]
    assert "ports" not in worker


def test_admin_password_comes_from_the_host_and_is_required() -> None:
    value = _environment(_services()["api"])["VIZMO_ADMIN_PASSWORD"]
    match = ENV_FROM_HOST.match(value)
    assert match, value  # ${NAME:?message}: compose refuses to start without it
    assert match["name"] == "VIZMO_ADMIN_PASSWORD"


def test_database_url_points_at_the_postgres_service() -> None:
    services = _services()
    url = make_url(_environment(services["api"])["VIZMO_DATABASE_URL"])
    assert url.drivername == "postgresql+psycopg"
    assert url.host == "postgres" and url.host in services
    assert url.port == 5432
    postgres = _environment(services["postgres"])
    assert url.username == postgres["POSTGRES_USER"]
    assert url.password == postgres["POSTGRES_PASSWORD"]
    assert url.database == postgres["POSTGRES_DB"]


def test_redis_url_points_at_the_redis_service() -> None:
    services = _services()
    url = make_url(_environment(services["api"])["VIZMO_REDIS_URL"])
    assert url.drivername == "redis"
    assert url.host == "redis" and url.host in services
    assert url.port == 6379


def test_images_match_the_servers_the_tests_run() -> None:
    services = _services()
    # tests/servers.py runs Debian 12's postgresql-15; production must run the same major version.
    image, _, tag = services["postgres"]["image"].partition(":")
    assert image == "postgres" and tag.split(".")[0] == "15"
    assert services["redis"]["image"] == "redis:7"  # Debian 12's redis-server is 7.0


def test_command_parses_tells_good_from_bad() -> None:
    assert command_parses(["vizmo", "info", "some.env"])
    assert not command_parses(["vizmo", "no-such-command"])
    assert not command_parses(["vizmo", "info"])  # a missing argument
    assert not command_parses(["python", "info", "some.env"])
    assert not command_parses([])


@pytest.mark.parametrize("name", APP_SERVICES)
def test_app_commands_parse_with_the_real_cli(name: str) -> None:
    argv = _argv(_services()[name]["command"])
    assert command_parses(argv), f"{name}: `{shlex.join(argv)}` is not a valid vizmo command"


def test_worker_runs_the_celery_worker() -> None:
    argv = _argv(_services()["worker"]["command"])
    assert argv[:2] == ["vizmo", "worker"]
    args = cli.build_parser().parse_args(argv[1:])
    assert args.command == "worker"
    assert args.redis is None  # from VIZMO_REDIS_URL, which the service sets
    assert "VIZMO_REDIS_URL" in _environment(_services()["worker"])


def test_api_serves_on_the_published_port_and_data_volume() -> None:
    argv = _argv(_services()["api"]["command"])
    assert argv[:2] == ["vizmo", "serve"]
    options = dict(zip(argv[2::2], argv[3::2], strict=True))
    assert options == {"--host": "0.0.0.0", "--port": "8000", "--data": "/data"}


def _dockerfile_stages() -> list[list[str]]:
    """The Dockerfile's instructions (continuations joined, comments dropped), stage by
    stage: each list starts with its FROM."""
    lines = [
        line.strip()
        for line in DOCKERFILE.read_text().replace("\\\n", " ").splitlines()
        if line.strip() and not line.lstrip().startswith("#")
    ]
    stages: list[list[str]] = []
    for line in lines:
        if line.startswith("FROM "):
            stages.append([])
        assert stages, f"an instruction before the first FROM: {line}"
        stages[-1].append(line)
    return stages


def _environment_of(stage: list[str]) -> dict[str, str]:
    """The variables a stage's ENV instructions set (the KEY=value form)."""
    variables: dict[str, str] = {}
    for line in stage:
        if line.startswith("ENV "):
            for item in shlex.split(line.removeprefix("ENV ")):
                name, _, value = item.partition("=")
                variables[name] = value
    return variables


def test_dockerfile_installs_the_backend() -> None:
    lines = _dockerfile_stages()[-1]
    assert lines[0] == "FROM python:3.11-slim-bookworm"
    assert any(re.fullmatch(r"COPY backend/? \S+", line) for line in lines)
    assert any(re.match(r"RUN pip install .*backend", line) for line in lines)
    cmd = next(line for line in lines if line.startswith("CMD "))
    assert command_parses(yaml.safe_load(cmd.removeprefix("CMD ")))  # JSON-array (exec) form


def test_dockerfile_builds_the_web_app_where_the_settings_look() -> None:
    *builds, app = _dockerfile_stages()
    named = {
        match["name"]: stage
        for stage in builds
        if (match := re.fullmatch(r"FROM node:20-bookworm-slim AS (?P<name>\S+)", stage[0]))
    }
    assert len(named) == 1, [stage[0] for stage in builds]
    ((name, stage),) = named.items()
    workdir = next(line.split()[1] for line in stage if line.startswith("WORKDIR "))
    # The build imports ../shared-schema/ts: it sits beside frontend/ as in the repository.
    copies = {line.split()[-1].rstrip("/"): line for line in stage if line.startswith("COPY ")}
    assert copies[workdir].startswith("COPY frontend/"), copies
    assert copies[str(Path(workdir).parent / "shared-schema")].startswith("COPY shared-schema/")
    runs = [line for line in stage if line.startswith("RUN ")]
    assert runs == ["RUN npm ci --no-audit --no-fund", "RUN npm run build"], runs
    copied = [line.split() for line in app if line.startswith(f"COPY --from={name} ")]
    assert len(copied) == 1, app
    source, target = copied[0][2:]
    assert source.rstrip("/") == f"{workdir}/dist"
    assert _environment_of(app)["VIZMO_FRONTEND"] == target.rstrip("/")
