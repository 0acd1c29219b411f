"""Every reader meets mutated files with a FormatError and nothing else."""

from __future__ import annotations

import atexit
import shutil
import tempfile
from pathlib import Path

import pytest

from tests.mutations import assert_only_format_errors
from tests.samples_cfg import write_samples as write_cfg_samples
from tests.samples_env import write_samples as write_env_samples
from tests.samples_vizmo import write_samples as write_vizmo_samples
from tests.samples_xml import write_samples as write_xml_samples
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
def test_mutated_sample_raises_only_format_error(sample: Path) -> None:
    target = sample.with_name("mutant-" + sample.name)

    def read_mutant(data: bytes) -> object:
        target.write_bytes(data)
        return read(target)

    assert_only_format_errors(read_mutant, sample.read_bytes(), None, 1500)
