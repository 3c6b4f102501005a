"""Shared fixtures of the Python module's tests: the cohex binary the module is compared with,
the authors' data, the tiny Hugging Face models, a temporary folder."""

import os
import subprocess
from pathlib import Path

import pytest

SOURCE = Path(__file__).resolve().parents[2]


def _first_dir(*candidates):
    for c in candidates:
        if c and Path(c).is_dir():
            return Path(c)
    return None


@pytest.fixture(scope="session")
def cohex_bin() -> Path:
    path = Path(os.environ.get("COHEX_BINARY", SOURCE / "build" / "cohex"))
    assert path.is_file(), f"the cohex binary is not at {path} (set COHEX_BINARY)"
    return path


@pytest.fixture(scope="session")
def coexp() -> Path:
    d = _first_dir(os.environ.get("COHEX_COEXP_DIR"), SOURCE / "data" / "coexp",
                   SOURCE.parent / "shared" / "coexp")
    assert d is not None, "the authors' data was not found (docs/getting-started.md)"
    return d


@pytest.fixture(scope="session")
def fixtures() -> Path:
    d = _first_dir(os.environ.get("COHEX_FIXTURES_DIR"), SOURCE.parent / "shared" / "fixtures"
                   / "hf-tiny")
    assert d is not None, "the golden fixtures (shared/fixtures/hf-tiny) were not found"
    return d


@pytest.fixture(scope="session")
def run_cli(cohex_bin):
    """Runs `cohex ARGS...`; returns the CompletedProcess (text)."""

    def run(*args, check=True):
        r = subprocess.run([str(cohex_bin), "-q", *map(str, args)], capture_output=True,
                           text=True, env={**os.environ, "OMP_WAIT_POLICY": "PASSIVE"})
        if check:
            assert r.returncode == 0, r.stderr
        return r

    return run


@pytest.fixture(scope="session")
def test_pairs(coexp) -> Path:
    return coexp / "preprocessed" / "test.csv"


@pytest.fixture(scope="session")
def datagen_config() -> Path:
    return SOURCE / "configs" / "datagen" / "paper-cf.json"
