"""A longer fuzz run of every reader than the one in ``make test``.

Mutates the same valid sample files (tests/samples_*.py) many more times and reports, per
sample, how many mutants were read, how many were refused with a FormatError, and any other
exception (which would be a bug: the script then exits 1).

    .venv/bin/python bench/fuzz_readers.py [--examples N] [--seconds S]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
import traceback
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from hypothesis import HealthCheck, given, settings

from tests.mutations import mutated
from tests.samples_cfg import write_samples as write_cfg_samples
from tests.samples_env import write_samples as write_env_samples
from tests.samples_vizmo import write_samples as write_vizmo_samples
from tests.samples_xml import write_samples as write_xml_samples
from vizmo.errors import FormatError
from vizmo.formats.registry import read


def fuzz(sample: Path, examples: int, deadline: float) -> tuple[int, int, list[str]]:
    """(read, refused, crashes) for ``examples`` mutants of one sample."""
    target = sample.with_name("mutant-" + sample.name)
    original = sample.read_bytes()
    counts = {"read": 0, "refused": 0}
    crashes: list[str] = []

    @settings(
        max_examples=examples,
        deadline=None,
        database=None,
        suppress_health_check=list(HealthCheck),
    )
    @given(mutated(original))
    def run(data: bytes) -> None:
        if time.monotonic() > deadline:
            return
        target.write_bytes(data)
        try:
            read(target)
            counts["read"] += 1
        except FormatError:
            counts["refused"] += 1
        except Exception:
            crashes.append(traceback.format_exc(limit=3) + f"input: {data[:200]!r}")

    run()
    return counts["read"], counts["refused"], crashes


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--examples", type=int, default=20_000, help="mutants per sample")
    parser.add_argument("--seconds", type=float, default=600, help="time limit for the whole run")
    args = parser.parse_args()
    deadline = time.monotonic() + args.seconds
    failed = False
    with tempfile.TemporaryDirectory() as folder:
        samples = [
            *write_env_samples(Path(folder) / "env"),
            *write_cfg_samples(Path(folder) / "cfg"),
            *write_xml_samples(Path(folder) / "xml"),
            *write_vizmo_samples(Path(folder) / "vizmo"),
        ]
        for sample in samples:
            ok, refused, crashes = fuzz(sample, args.examples, deadline)
            print(f"{sample.name:28s} read {ok:6d}  refused {refused:6d}  crashes {len(crashes)}")
            for crash in crashes[:3]:
                print(crash)
            failed |= bool(crashes)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
