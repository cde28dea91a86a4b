"""The cost of calling pdamp from Python on a small analysis (issue 38, item 6): 1000 points,
the mutual information and the spectrum, each timed as

- the Python call (`pdamp.mutual`: array checks, the Rust analysis, the report's JSON parsed
  and its lists turned into numpy arrays),
- the native call alone (`pdamp._native.mutual`: the same, without the JSON parse),
- the boundary alone (`pdamp._native.version()`: a call that does nothing),
- and what it replaces: the command line in a subprocess (`pdamp analyze mutual FILE --json`,
  the file written once beforehand).

    pip install ./python
    python3 python/bench/overhead.py              # PDAMP_BIN=target/release/pdamp by default

Median of CALLS calls each (one thread; the machine is shared, so medians, not minima).
"""

import json
import os
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

import pdamp
from pdamp import _native

CALLS = int(os.environ.get("CALLS", "200"))
BIN = os.environ.get("PDAMP_BIN", "target/release/pdamp")


def median_s(f, calls=CALLS):
    times = []
    for _ in range(calls):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def main():
    x, dt = pdamp.generate("lorenz", 1000, dt=0.01)
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "x.csv"
        path.write_text("x\n" + "\n".join(repr(float(v)) for v in x) + "\n")
        cli = [BIN, "analyze", "mutual", str(path), "-c", "x", "--json"]
        assert json.loads(subprocess.run(cli, capture_output=True, check=True).stdout) \
            == pdamp.mutual(x, name="x").raw, "the CLI and Python disagree"
        rows = [
            ("boundary: _native.version()", median_s(_native.version)),
            ("pdamp.mutual (1000 points)", median_s(lambda: pdamp.mutual(x))),
            ("_native.mutual (no JSON parse)", median_s(lambda: _native.mutual(x, "x", 16, 20))),
            ("pdamp.spectrum (1000 points)", median_s(lambda: pdamp.spectrum(x, dt))),
            ("CLI subprocess: pdamp analyze mutual", median_s(
                lambda: subprocess.run(cli, capture_output=True, check=True), calls=max(CALLS // 10, 5))),
        ]
    print("| call | median time |")
    print("|---|---|")
    for name, s in rows:
        print(f"| {name} | {s * 1e6:.1f} µs |")


if __name__ == "__main__":
    main()
