"""The API against its own OpenAPI document (schemathesis): requests generated from each
operation's declared parameters and bodies, sent by a caller who logged in, give no 5xx,
and every answer matches the schema and media type declared for its status. The document
is the committed ``shared-schema/openapi.json``, which CI checks is the app's."""

from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import schemathesis
from argon2 import PasswordHasher
from fastapi.testclient import TestClient
from hypothesis import HealthCheck, settings
from schemathesis.checks import not_a_server_error
from schemathesis.specs.openapi.checks import content_type_conformance, response_schema_conformance

from tests.api_support import Api, make_app
from vizmo.api.seeding import seed_demos
from vizmo.store import accounts

DOCUMENT = Path(__file__).parents[1] / "shared-schema" / "openapi.json"
EXAMPLES = int(os.environ.get("VIZMO_CONTRACT_EXAMPLES", "4"))
"""Generated requests per operation: 4 in ``make test``, 200 in ``make contract``."""
schema = schemathesis.openapi.from_path(DOCUMENT)


@pytest.fixture(scope="module")
def caller(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[TestClient, str, str]]:
    """The app, the admin's API token, and the id of a workspace of theirs (the narrow
    demo's files), so that requests reach past "no such workspace"."""
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(accounts, "_hasher", PasswordHasher(time_cost=1, memory_cost=1024))
        folder = tmp_path_factory.mktemp("contract")
        with Api(make_app(folder / "data", None)) as api:
            workspace = seed_demos(api.app.state.services)[0]
            client = TestClient(api.app, raise_server_exceptions=False)
            yield client, api.token("admin"), workspace


def _part(value: Any) -> Any:
    """A generated multipart value as the HTTP client can send it, bytes or text (the
    generator may make a number of a binary field, which no client could send)."""
    if isinstance(value, list):
        return [_part(v) for v in value]
    return value if isinstance(value, str | bytes) else str(value)


@schema.parametrize()
@settings(
    max_examples=EXAMPLES,
    deadline=None,
    suppress_health_check=list(HealthCheck),
    derandomize=True,
)
def test_no_server_error_and_answers_match_their_schema(
    case: Any, caller: tuple[TestClient, str, str]
) -> None:
    client, token, workspace = caller
    if "workspace_id" in (case.path_parameters or {}):
        case.path_parameters["workspace_id"] = workspace
    if case.media_type == "multipart/form-data" and isinstance(case.body, dict):
        case.body = {name: _part(value) for name, value in case.body.items()}
    sent = case.as_transport_kwargs(
        base_url="http://testserver", headers={"Authorization": f"Bearer {token}"}
    )
    response = client.request(**sent)
    response.request.read()  # a multipart upload streams: the checks read what was sent
    case.validate_response(
        response,
        checks=[not_a_server_error, response_schema_conformance, content_type_conformance],
    )
