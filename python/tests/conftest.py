"""Shared fixtures: the `pdamp` command line the Python package is compared with."""

import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def cli():
    """A function running `pdamp ARGS...`, returning the completed process (checked).

    The binary: $PDAMP_BIN, else the checkout's target/release/pdamp or target/debug/pdamp
    (the one `cargo test` builds)."""
    candidates = [os.environ.get("PDAMP_BIN")] if os.environ.get("PDAMP_BIN") else [
        ROOT / "target" / "release" / "pdamp",
        ROOT / "target" / "debug" / "pdamp",
    ]
    found = [Path(c) for c in candidates if c and Path(c).exists()]
    if not found:
        pytest.fail(f"no pdamp binary at {candidates}; build it or set PDAMP_BIN")
    binary = str(max(found, key=lambda p: p.stat().st_mtime))

    def run(*args, check=True, **kw):
        p = subprocess.run([binary, *map(str, args)], capture_output=True, text=True, **kw)
        if check and p.returncode != 0:
            raise AssertionError(f"pdamp {' '.join(map(str, args))} failed:\n{p.stderr}")
        return p

    run.binary = binary
    return run
