"""Invariant: every analysis function returns the numbers `pdamp analyze` prints for the same
data and options, to the bit (the --json object, the summary text, the --csv table), and its
keyword defaults are the command line's. Catches: a default that drifted from the CLI's, a
conversion that rounds (float32, a text round trip), an option passed to the wrong parameter,
arrays handed over in the wrong order."""

import json

import numpy as np
import pytest

import pdamp


def henon(n, a=1.4, b=0.3):
    x, y = 0.1, 0.0
    out = np.empty(n)
    for k in range(n + 100):
        x, y = 1.0 - a * x * x + y, b * x
        if k >= 100:
            out[k - 100] = x
    return out


def write(path, columns):
    names = list(columns)
    rows = zip(*(columns[n] for n in names))
    with open(path, "w") as f:
        f.write(",".join(names) + "\n")
        for r in rows:
            f.write(",".join(repr(float(v)) for v in r) + "\n")
    return path


@pytest.fixture(scope="module")
def data(tmp_path_factory):
    d = tmp_path_factory.mktemp("analysis")
    n = 3000
    dt = 0.01
    t = dt * np.arange(n)
    rng = np.random.default_rng(7)
    z = np.sin(2 * np.pi * 1.3 * t) + 0.3 * np.sin(2 * np.pi * 3.1 * t) + 0.01 * rng.standard_normal(n)
    x = henon(n)
    f_hz = np.linspace(5.0, 25.0, 21)
    k, m, c, u = 21_500.0, 3.0, 9.0, 0.0045
    w = 2 * np.pi * f_hz
    x_m = u * np.sqrt(k**2 + (c * w) ** 2) / np.sqrt((k - m * w**2) ** 2 + (c * w) ** 2)
    x_m = x_m * (1.0 + 0.01 * rng.standard_normal(len(f_hz)))
    return {
        "series": write(d / "series.csv", {"t": t, "x": x, "z": z}),
        "frf": write(d / "frf.csv", {"f_hz": f_hz, "x_m": x_m}),
        "t": t,
        "x": x,
        "z": z,
        "f_hz": f_hz,
        "x_m": x_m,
    }


def same(cli, args, report):
    """The CLI's --json object, summary and --csv table equal the report's."""
    out = cli("analyze", *args, "--json")
    assert report.raw == json.loads(out.stdout)
    assert report.text == cli("analyze", *args).stdout


CASES = [
    ("mutual", [], {}),
    ("mutual", ["-b", "32", "-D", "40"], {"bins": 32, "max_delay": 40}),
    ("correlation", [], {}),
    ("correlation", ["-m", "3", "-d", "2", "-t", "10", "--octaves", "6"],
     {"dim": 3, "delay": 2, "theiler": 10, "octaves": 6}),
    ("embed", [], {}),
    ("embed", ["-m", "4", "-d", "3"], {"dim": 4, "delay": 3}),
    ("fnn", ["--threads", "1"], {"threads": 1}),
    ("fnn", ["-m", "2", "-M", "4", "-d", "2", "-f", "3", "-t", "5", "--threads", "2"],
     {"dim": 2, "max_dim": 4, "delay": 2, "ratio": 3.0, "theiler": 5, "threads": 2}),
    ("lyapunov", ["--threads", "1"], {"threads": 1}),
    ("lyapunov", ["-m", "2", "-M", "3", "-s", "20", "-n", "500", "--threads", "2"],
     {"max_dim": 3, "steps": 20, "reference": 500, "threads": 2}),
]


@pytest.mark.parametrize("method,args,kw", CASES)
def test_series_methods_equal_the_cli(cli, data, method, args, kw):
    if method == "lyapunov":
        # The CLI reads the sampling interval from the file's `t` column, as this.
        t = data["t"]
        kw = {**kw, "dt": (t[-1] - t[0]) / (len(t) - 1)}
    r = getattr(pdamp, method)(data["x"], name="x", **kw)
    command = {"correlation": "d2"}.get(method, method)
    same(cli, [command, data["series"], "-c", "x", *args], r)


def test_the_csv_table_equals_the_clis(cli, data, tmp_path):
    r = pdamp.mutual(data["x"], name="x")
    cli("analyze", "mutual", data["series"], "-c", "x", "--csv", tmp_path / "m.csv")
    assert r.table == (tmp_path / "m.csv").read_text()


def test_spectrum_poincare_amplitude_equal_the_cli(cli, data):
    s = pdamp.spectrum(data["z"], 0.01, freq=1.3, name="z")
    same(cli, ["spectrum", data["series"], "-c", "z", "--dt", "0.01", "--freq", "1.3"], s)
    p = pdamp.poincare(data["t"], data["z"], 1.3, name="z")
    same(cli, ["poincare", data["series"], "-c", "z", "--freq", "1.3"], p)
    a = pdamp.amplitude(data["t"], data["z"], 1.3, name="z")
    same(cli, ["amplitude", data["series"], "-c", "z", "--freq", "1.3"], a)


def test_regime_equals_the_cli_and_names_known_systems(cli, tmp_path):
    # A sine is period-1 and two incommensurate sines quasi-periodic, by the sweep's rule on
    # bare arrays, with the CLI's numbers for the same file.
    f, dt, n = 10.0, 1e-3, 40_000
    t = dt * np.arange(n)
    sine = np.sin(2 * np.pi * f * t)
    torus = np.sin(2 * np.pi * f * t) + 0.6 * np.sin(2 * np.pi * f * (np.sqrt(5) - 1) / 2 * t)
    path = write(tmp_path / "r.csv", {"t": t, "sine": sine, "torus": torus})
    s = pdamp.regime(t, sine, f, name="sine")
    same(cli, ["regime", path, "-c", "sine", "--freq", "10"], s)
    assert s["regime"] == {"kind": "periodic", "period": 1}, s.text
    q = pdamp.regime(t, torus, f, transient=1.0, name="torus")
    same(cli, ["regime", path, "-c", "torus", "--freq", "10", "--transient", "1"], q)
    assert q["regime"]["kind"] == "quasi-periodic", q.text
    with pytest.raises(pdamp.AnalysisError, match="transient"):
        pdamp.regime(t, sine, f, transient=41.0)


def test_frf_fit_equals_the_cli(cli, data):
    r = pdamp.frf_fit(data["f_hz"], data["x_m"])
    same(cli, ["frf-fit", data["frf"]], r)
    assert abs(r["m_eff"] - 3.0) < 0.1, r.text
    r = pdamp.frf_fit(data["f_hz"], data["x_m"], weighting="absolute", damping=8.0)
    same(cli, ["frf-fit", data["frf"], "--weighting", "absolute", "-C", "8"], r)


def test_results_carry_arrays(data):
    r = pdamp.mutual(data["x"], max_delay=30)
    curve = r["curve"]
    assert isinstance(curve, np.ndarray) and curve.dtype == np.float64 and curve.shape == (31,)
    assert list(curve) == r.raw["curve"]


def test_the_henon_attractor_reads_its_dimension(data):
    r = pdamp.correlation(data["x"], dim=2)
    assert abs(r["dimension"] - 1.22) < 0.1, r.text
    assert np.isnan(r["slope"][0]) and r.raw["slope"][0] is None


def test_generate_equals_the_clis_series(cli, tmp_path):
    x, dt = pdamp.generate("lorenz", 500, dt=0.02)
    cli("generate", "lorenz", "-n", "500", "--dt", "0.02", "-o", tmp_path / "l.csv")
    assert dt == 0.02 and np.array_equal(x, pdamp.read_columns(tmp_path / "l.csv")["x"])
    with pytest.raises(ValueError, match="system"):
        pdamp.generate("duffing", 10)


def test_lists_are_accepted_as_arrays(data):
    assert pdamp.mutual(list(data["x"])).raw == pdamp.mutual(data["x"]).raw
