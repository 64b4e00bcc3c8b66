"""Shared fixtures: the `tbus` binary of the same build (for the bit-identity
tests) and a hard bound on the whole session's time."""

from __future__ import annotations

import faulthandler
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

# No test may hang the verify step: after 15 minutes the session dumps every
# thread's stack and exits.
faulthandler.dump_traceback_later(900, exit=True)


def _find_bin() -> str | None:
    env = os.environ.get("TBUS_BIN")
    if env:
        return env
    target = os.environ.get("CARGO_TARGET_DIR", str(Path(__file__).resolve().parents[2] / "target"))
    for profile in ("release-checked", "release"):
        p = Path(target) / profile / "tbus"
        if p.is_file():
            return str(p)
    return shutil.which("tbus")


@pytest.fixture(scope="session")
def tbus_bin() -> str:
    b = _find_bin()
    if b is None:
        pytest.fail("no tbus binary: set TBUS_BIN (cargo build -p tbus) for the CLI comparisons")
    return b


@pytest.fixture
def cli(tbus_bin, tmp_path):
    """Runs the tbus binary in a fresh directory; returns that directory."""

    def run(*args: str) -> Path:
        r = subprocess.run([tbus_bin, *args], cwd=tmp_path, capture_output=True, text=True, timeout=300)
        assert r.returncode == 0, r.stderr
        return tmp_path

    return run
