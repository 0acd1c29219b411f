"""Every reader meets mutated files with a FormatError and nothing else."""

from __future__ import annotations

import atexit
import shutil
import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings

from tests.mutations import mutated
from tests.samples_cfg import write_samples as write_cfg_samples
from tests.samples_env import write_samples as write_env_samples
from tests.samples_vizmo import write_samples as write_vizmo_samples
from tests.samples_xml import write_samples as write_xml_samples
from vizmo.errors import FormatError
from vizmo.formats.registry import read

# Written at collection, once per test process (xdist workers each get their own copy).
SAMPLES = Path(tempfile.mkdtemp(prefix="vizmo-fuzz-"))
atexit.register(shutil.rmtree, SAMPLES, ignore_errors=True)
SAMPLE_FILES = [
    *write_env_samples(SAMPLES / "env"),
    *write_cfg_samples(SAMPLES / "cfg"),
    *write_xml_samples(SAMPLES / "xml"),
    *write_vizmo_samples(SAMPLES / "vizmo"),
]


def _name(sample: Path) -> str:
    return str(sample.relative_to(SAMPLES))


@pytest.mark.parametrize("sample", SAMPLE_FILES, ids=_name)
def test_sample_reads(sample: Path) -> None:
    read(sample)


@pytest.mark.parametrize("sample", SAMPLE_FILES, ids=_name)
def test_mutated_sample_raises_only_format_error(
    sample: Path, tmp_path_factory: pytest.TempPathFactory
) -> None:
    original = sample.read_bytes()
    target = sample.with_name("mutant-" + sample.name)

    @settings(
        max_examples=1500,
        deadline=None,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
        database=None,
    )
    @given(mutated(original))
    def check(data: bytes) -> None:
        target.write_bytes(data)
        try:
            read(target)
        except FormatError as error:
            assert error.file is not None
            assert str(error)

    check()
