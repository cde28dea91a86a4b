"""The paper's Fig. 8 from committed records, with numpy, matplotlib and pdamp's Python API:
the attractor of the bed's centre of mass, reconstructed in delay coordinates
(z_com(t), z_com(t + τ)), at 5.5, 13, 14.5 and 21 Hz, from the 196.83-s runs in
reference/paper/long/ (their compact records).

τ is the first minimum of the mutual information (16 boxes), as the sweep chooses it; the
regime in each title is the committed analysis.json's verdict. Run from the top of a checkout:

    pip install ./python matplotlib
    python3 examples/python/fig8_attractors.py            # writes fig8-attractors.png
    python3 examples/python/fig8_attractors.py out.png    # or to a path of your choosing

`pdamp figures` draws the same panels in Rust (reference/paper/long/figures/).
"""

import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # a file, not a window: the script runs headless too
import matplotlib.pyplot as plt
import numpy as np

import pdamp

LONG = Path(__file__).resolve().parents[2] / "reference" / "paper" / "long"
FREQUENCIES_HZ = [5.5, 13.0, 14.5, 21.0]
TRANSIENT_S = 10.0  # the long runs' transient (reference/paper/long/plan.json)


def attractor(f_hz):
    """(z_com in the steady window, τ in samples, the committed verdict) of the run at f.

    The compact record (src/analysis/record.rs) keeps z_com at every `stride`-th output
    sample, about 40 a period, and one row per forcing period with its first output sample.
    The window starts at the period nearest the transient, as the sweep's does."""
    run = LONG / f"f-{f_hz:07.3f}Hz"
    record = json.loads((run / "record.json").read_text())
    # numpy, not pdamp.read_columns: a record's last, partial period has NaN cells.
    periods = np.genfromtxt(run / "record-periods.csv", delimiter=",", names=True, skip_header=1)
    first = round(TRANSIENT_S * f_hz)
    first_sample = int(periods["first_sample"][np.searchsorted(periods["period"], first)])
    stride = record["stride"]
    z_com = pdamp.read_columns(run / "record-resampled.csv")["z_com"]
    y = np.ascontiguousarray(z_com[-(-first_sample // stride) :])
    # τ: the first minimum of the mutual information (16 boxes) within two periods, else a
    # quarter period, as the sweep chooses it (src/analysis/response.rs).
    per_period = round(1.0 / (f_hz * record["output_interval_s"] * stride))
    tau = pdamp.mutual(y, bins=16, max_delay=min(2 * per_period, len(y) - 2))["first_minimum"]
    tau = max(per_period // 4, 1) if tau is None else int(tau)
    committed = json.loads((run / "analysis.json").read_text())["payload"]
    swept = committed["mi_delay_periods"]
    committed["tau_samples"] = "none" if swept is None else round(swept * per_period)
    return y, tau, committed


def main(out):
    fig, axes = plt.subplots(2, 2, figsize=(9, 8.5))
    for ax, f in zip(axes.flat, FREQUENCIES_HZ):
        y, tau, committed = attractor(f)
        print(f"{f} Hz: τ = {tau} samples (the sweep's: {committed['tau_samples']}), {len(y)} points, "
              f"{committed['regime']['kind']}")
        ax.plot(1e3 * y[:-tau], 1e3 * y[tau:], lw=0.2, color="tab:blue")
        kind = committed["regime"]["kind"]
        if kind == "periodic":
            kind = f"period-{committed['regime']['period']}"
        ax.set_title(f"f = {f} Hz ({kind}): τ = {tau} samples", fontsize=10)
        ax.set_xlabel("z_com(t) (mm)")
        ax.set_ylabel("z_com(t + τ) (mm)")
    fig.suptitle("Fig. 8: reconstructed attractors of the bed's centre of mass, 196.83 s runs")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "fig8-attractors.png")
