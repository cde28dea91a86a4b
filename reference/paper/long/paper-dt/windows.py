#!/usr/bin/env python3
"""The paper's δt against the sweep's, window by window (issue 16 item 5).

Reads the committed compact records (no pdamp build needed, standard library only):

    cd reference/paper/long/paper-dt && python3 windows.py [10.5 11 8]

For each frequency, the run at the paper's δt = 8.75e-8 s (this directory, fast engine) and the
run at the sweep's δt = 1.75e-7 s (`../f-XXX.XXXHz`, reference engine) are cut into 10-s windows
from t = 10 s (the sweep's transient). In each window: the two largest Hann-windowed amplitudes
of z_com between 0.3 f and 0.7 f, where 10.5 and 11 Hz put their peaks around f/2, or between
0.1 f and 0.95 f at 8 Hz, whose torus puts them at f2 and f - f2 with f2 = 1.07 Hz (one-sided,
as `pdamp analyze spectrum`; a 10-s window resolves 0.1 Hz), with their frequencies; the box's
half peak-to-peak amplitude and the floor impacts per period, averaged over the periods that
begin in the window. So whether the two runs
are in the same state, and whether that state is steady, can be read off the rows.
"""
import csv
import os
import re
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "ensemble-13"))
from states import amplitude  # noqa: E402  (the one Hann-windowed amplitude of both scripts)

WINDOW_S = 10.0
TRANSIENT_S = 10.0
# Where each frequency's motion puts its two largest peaks below f, as fractions of f.
BANDS = {8.0: (0.1, 0.95)}
BAND = (0.3, 0.7)


def peaks(seg, lo, hi, dt, step=0.02):
    """The two largest local maxima of the amplitude on a grid of `step` Hz in [lo, hi]."""
    grid = [lo + step * i for i in range(int((hi - lo) / step) + 1)]
    a = [amplitude(seg, f, dt) for f in grid]
    local = [(a[i], grid[i]) for i in range(1, len(a) - 1) if a[i] >= a[i - 1] and a[i] >= a[i + 1]]
    return sorted(local, reverse=True)[:2]


def run(path, f):
    if not os.path.exists(os.path.join(path, "record-resampled.csv")):
        path += ".partial"  # still under way: its record so far, whose windows are final
        if not os.path.exists(os.path.join(path, "record-resampled.csv")):
            return None, path
    lines = open(os.path.join(path, "record-resampled.csv")).read().split("\n")
    dt = float(re.search(r"t = k \* ([0-9.e-]+) s", lines[0]).group(1))
    z = [float(l.split(",")[0]) for l in lines if l and l[0] not in "#z"]
    periods = [
        r for r in csv.DictReader(
            l for l in open(os.path.join(path, "record-periods.csv")) if not l.startswith("#")
        )
    ]
    w = int(round(WINDOW_S / dt))
    rows = []
    for k in range(int(round(TRANSIENT_S / dt)), len(z) - w + 1, w):
        t0 = k * dt
        seg = z[k : k + w]
        m = sum(seg) / w
        seg = [x - m for x in seg]
        lo, hi = BANDS.get(f, BAND)
        p = peaks(seg, lo * f, hi * f, dt)
        inside = [r for r in periods if t0 <= float(r["t_first"]) < t0 + WINDOW_S]
        half = sum((float(r["z_max"]) - float(r["z_min"])) / 2 for r in inside) / max(len(inside), 1)
        floor = sum(float(r["floor_impacts"]) for r in inside) / max(len(inside), 1)
        rows.append((t0, p, half, floor))
    return rows, path


def main():
    freqs = [float(a) for a in sys.argv[1:]] or [10.5, 11.0, 8.0]
    for f in freqs:
        name = f"f-{f:07.3f}Hz"
        for label, path in [("paper's δt (fast)", name), ("sweep's δt (reference)", f"../{name}")]:
            rows, where = run(path, f)
            if rows is None:
                print(f"{f} Hz, {label}: no record ({where})")
                continue
            lo, hi = BANDS.get(f, BAND)
            print(f"{f} Hz, {label} ({where}): window start s, the two largest z_com peaks in {lo}-{hi} f (Hz: mm), box half p-p mm, floor impacts a period")
            for t0, p, half, floor in rows:
                ps = "  ".join(f"{fr:6.2f}: {1e3 * a:5.2f}" for a, fr in p)
                print(f"  {t0:6.1f}  {ps:28s}  {1e3 * half:6.3f}  {floor:4.2f}")
        print()


if __name__ == "__main__":
    main()
