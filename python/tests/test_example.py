"""Invariant: examples/python/fig8_attractors.py (issue 38, item 7) redraws the paper's Fig. 8
from the committed records with the Python API, choosing each delay as the sweep did: its τ
equals the committed analysis.json's wherever the sweep chose one. Catches: an example that
rots as the API or the record format changes, a window or delay the example reads differently
from the sweep."""

import re
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("matplotlib")

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "python" / "fig8_attractors.py"


def test_the_example_redraws_fig8_with_the_sweeps_delays(tmp_path):
    out = tmp_path / "fig8.png"
    run = subprocess.run([sys.executable, EXAMPLE, out], capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr
    assert out.stat().st_size > 10_000
    rows = re.findall(r"^([\d.]+) Hz: τ = (\d+) samples \(the sweep's: (\w+)\)", run.stdout, re.M)
    assert [r[0] for r in rows] == ["5.5", "13.0", "14.5", "21.0"], run.stdout
    chosen = [(ours, theirs) for _, ours, theirs in rows if theirs != "none"]
    assert len(chosen) >= 3 and all(ours == theirs for ours, theirs in chosen), run.stdout
