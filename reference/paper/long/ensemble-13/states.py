#!/usr/bin/env python3
"""The two states of the 13-Hz bed, window by window (issue 16 item 5).

Reads the committed compact records (no pdamp build needed, standard library only):

    cd reference/paper/long/ensemble-13 && python3 states.py

For each run, z_com is cut into 5-s windows; in each, the largest Hann-windowed amplitude in
the f/3 band (4.0-4.7 Hz) and in the f/2 band (6.0-7.0 Hz) is taken (one-sided amplitude,
as `pdamp analyze spectrum`). A window is state A if its f/3 amplitude exceeds 10 mm, B if it
is below 5 mm, '?' between (a switch inside the window). Then, over the forcing periods from
t = 10 s on (the sweep's transient) that begin in A or in B windows: floor and ceiling impacts
per period, the mean of z_com's maximum and the box's half peak-to-peak amplitude.
"""
import csv
import math
import os
import re

WINDOW_S = 5.0
TRANSIENT_S = 10.0
RUNS = [
    ("seed 1 (the committed run)", "../f-013.000Hz"),
    ("seed 2", "seed2/f-013.000Hz"),
    ("seed 3", "seed3/f-013.000Hz"),
    ("from rest", "rest/f-013.000Hz"),
    ("paper dt", "paper-dt/f-013.000Hz"),
]


def amplitude(seg, freq, dt):
    n = len(seg)
    c = s = 0.0
    w = 2 * math.pi * freq * dt
    for k, x in enumerate(seg):
        h = 0.5 - 0.5 * math.cos(2 * math.pi * k / (n - 1))
        c += x * h * math.cos(w * k)
        s += x * h * math.sin(w * k)
    return 4 * math.hypot(c, s) / n


def band(seg, lo, hi, dt, step=0.02):
    return max(amplitude(seg, lo + step * i, dt) for i in range(int((hi - lo) / step) + 1))


def windows(path):
    lines = open(os.path.join(path, "record-resampled.csv")).read().split("\n")
    dt = float(re.search(r"t = k \* ([0-9.e-]+) s", lines[0]).group(1))
    z = [float(l) for l in lines if l and l[0] not in "#z"]
    w = int(WINDOW_S / dt)
    out = []
    for k in range(0, len(z) - w + 1, w):
        seg = z[k : k + w]
        m = sum(seg) / w
        seg = [x - m for x in seg]
        a3, a2 = band(seg, 4.0, 4.7, dt), band(seg, 6.0, 7.0, dt)
        state = "A" if a3 > 10e-3 else ("B" if a3 < 5e-3 else "?")
        out.append((k * dt, state, a3, a2))
    return out


def main():
    for name, path in RUNS:
        if not os.path.exists(os.path.join(path, "record-resampled.csv")):
            # A run still under way: its record so far (`.partial`), whose windows are final.
            path += ".partial"
            if not os.path.exists(os.path.join(path, "record-resampled.csv")):
                print(f"{name}: no record\n")
                continue
            name += " (under way: its record so far)"
        ws = windows(path)
        after = [w for w in ws if w[0] >= TRANSIENT_S]
        n_a = sum(w[1] == "A" for w in after)
        print(f"{name} ({path}): {n_a} of {len(after)} windows after {TRANSIENT_S:.0f} s in A")
        print("  " + " ".join(f"{t:.0f}:{s}" for t, s, _, _ in ws))
        state_at = lambda t: ws[min(int(t / WINDOW_S), len(ws) - 1)][1]
        rows = csv.DictReader(
            l for l in open(os.path.join(path, "record-periods.csv")) if not l.startswith("#")
        )
        acc = {"A": [0, 0.0, 0.0, 0.0, 0.0], "B": [0, 0.0, 0.0, 0.0, 0.0]}
        for r in rows:
            t = float(r["t_first"])
            s = state_at(t)
            if t < TRANSIENT_S or s not in acc:
                continue
            a = acc[s]
            a[0] += 1
            a[1] += float(r["floor_impacts"])
            a[2] += float(r["ceiling_impacts"])
            a[3] += float(r["z_com_max"])
            a[4] += (float(r["z_max"]) - float(r["z_min"])) / 2
        for s, (n, fl, ce, zm, half) in acc.items():
            amp = [w for w in after if w[1] == s]
            if n == 0:
                continue
            print(
                f"  {s}: {n} periods; f/3 {1e3 * sum(w[2] for w in amp) / len(amp):.1f} mm, "
                f"f/2 {1e3 * sum(w[3] for w in amp) / len(amp):.1f} mm (window means); "
                f"floor {fl / n:.2f}, ceiling {ce / n:.2f} impacts a period; "
                f"z_com max {1e3 * zm / n:.1f} mm; box {1e3 * half / n:.2f} mm half p-p"
            )
        print()


if __name__ == "__main__":
    main()
