"""pdamp against the Python tools people use instead (issue 38, item 6): nolds and neurokit2
on the same Hénon and Lorenz series, the maximal Lyapunov exponent and the correlation
dimension, each method's answer beside the known value and its time, measured in one run.

    pip install ./python "nolds==0.5.2" neurokit2
    OMP_NUM_THREADS=1 python3 python/bench/peers.py          # prints the table of BENCHMARKS.md

Every code gets the same arrays (pdamp.generate), one thread (pdamp's threads=1; numpy's BLAS
by OMP_NUM_THREADS=1), best of REPEATS wall times. nolds 0.6.3 does not import on Python
3.11.7 (its datasets module), hence 0.5.2. The methods differ: pdamp's Lyapunov exponent is
Kantz's (TISEAN's lyap_k, with a fitted scaling region and a verdict), nolds' and
neurokit2's are Rosenstein's; pdamp's dimension is the plateau of the local slopes (max norm),
nolds' and neurokit2's a fit of ln C against ln r over a fixed range (Euclidean norm).
"""

import os
import time

import numpy as np

import pdamp

REPEATS = int(os.environ.get("REPEATS", "3"))


def best(f):
    times, out = [], None
    for _ in range(REPEATS):
        t = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - t)
    return out, min(times)


def main():
    import neurokit2 as nk
    import nolds

    henon, _ = pdamp.generate("henon", 5000)
    lorenz, dt = pdamp.generate("lorenz", 20000, dt=0.01)
    # For the dimension a coarser sampling, so that every code embeds at delay 1 (nolds 0.5.2's
    # corr_dim has no lag): 5000 points every 0.16 time units.
    coarse, _ = pdamp.generate("lorenz", 5000, dt=0.16)
    rows = []
    lyapunov = [
        # (series, name, known λ per sample, m, delay, Theiler window, Rosenstein's fit length)
        (henon, "Hénon x (5000)", 0.419, 2, 1, 0, 8),
        (lorenz, "Lorenz x (20000, dt 0.01)", 0.906 * dt, 3, 17, 100, 100),
    ]
    for x, name, lam, m, tau, theiler, traj in lyapunov:
        k, tk = best(lambda: pdamp.lyapunov(x, dim=m, max_dim=m + 1, delay=tau, steps=3 * traj,
                                            theiler=theiler, threads=1))
        r, tr = best(lambda: nolds.lyap_r(x, emb_dim=m, lag=tau, min_tsep=max(theiler, 10),
                                          trajectory_len=traj, fit="poly"))
        (nl, _), tn = best(lambda: nk.complexity_lyapunov(
            x, delay=tau, dimension=m, method="rosenstein1993",
            separation=max(theiler, 10), len_trajectory=traj))
        rows.append((name, "λ (per sample)", lam, [
            (f"pdamp Kantz ({k['verdict']})", k["lambda_per_sample"], tk),
            ("nolds lyap_r", r, tr),
            ("neurokit2 Rosenstein", nl, tn)]))
    dimension = [
        (henon, "Hénon x (5000)", 1.22, 2),
        (coarse, "Lorenz x (5000, dt 0.16)", 2.05, 3),
    ]
    for x, name, d2, m in dimension:
        c, tc = best(lambda: pdamp.correlation(x, dim=m))
        n, tn = best(lambda: nolds.corr_dim(x, emb_dim=m, fit="poly"))
        (nc, _), tn2 = best(lambda: nk.fractal_correlation(x, delay=1, dimension=m))
        rows.append((name, "D2", d2, [
            ("pdamp local slopes", c["dimension"], tc),
            ("nolds corr_dim", n, tn),
            ("neurokit2 fractal_correlation", nc, tn2)]))
    print("| series | quantity | known | code | value | wall s | pdamp faster by |")
    print("|---|---|---|---|---|---|---|")
    for name, q, known, results in rows:
        t0 = results[0][2]
        for code, v, t in results:
            v = "—" if v is None else f"{v:.4g}"
            print(f"| {name} | {q} | {known:.4g} | {code} | {v} | {t:.3f} | {t / t0:.1f}× |")


if __name__ == "__main__":
    main()
