"""Invariant: a run from Python is the run `pdamp run` makes: the same scene and options give
the same series.csv bytes, and the arrays hold exactly the values written there; Ctrl-C stops
it with its output kept and its summary saying it is incomplete, as on the command line.
Catches: an override applied to the wrong key, a different start (bed, cache, engine), a
series converted through a lossy path, a run that cannot be interrupted or loses its output."""

import json
import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import pdamp

SMALL = {"particles": {"count": 30}}


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    d = tmp_path_factory.mktemp("run")
    scene = pdamp.Scene(SMALL)
    (d / "scene.toml").write_text(scene.toml)
    return d, scene


def test_a_run_equals_the_clis_to_the_byte(cli, small):
    d, scene = small
    args = ["--freq", "13", "--duration", "0.01", "--engine", "fast"]
    cli("run", d / "scene.toml", *args, "--out", d / "cli", "--cache", d / "cache")
    r = pdamp.run(scene, freq=13.0, duration=0.01, engine="fast", out=d / "py",
                  cache=d / "cache", progress=False)
    assert r.complete and r.summary["frequency_hz"] == 13.0
    assert (d / "py" / "series.csv").read_bytes() == (d / "cli" / "series.csv").read_bytes()
    want = json.loads((d / "cli" / "summary.json").read_text())
    for key in ["scene_hash", "steps", "simulated_s", "particles", "balance_residual_j"]:
        assert r.summary[key] == want[key], key
    # The arrays are the file's values, parsed exactly.
    lines = (d / "cli" / "series.csv").read_text().splitlines()
    rows = [l for l in lines if not l.startswith("#")]
    header = rows[0].split(",")
    column = header.index("z_com")
    z = np.array([float(l.split(",")[column]) for l in rows[1:]])
    assert np.array_equal(r.series["z_com"], z)
    assert set(r.series) == set(header)


def test_the_reference_engine_and_a_dict_scene(cli, small):
    d, _ = small
    scene = pdamp.Scene({"particles": {"count": 30}, "excitation": {"frequency_hz": 9.0}})
    assert scene.to_dict()["excitation"]["frequency_hz"] == 9.0
    r = pdamp.run(scene, duration=0.005, out=d / "ref", cache=d / "cache", progress=False)
    assert r.summary["frequency_hz"] == 9.0 and r.complete
    cli("run", d / "scene.toml", "--freq", "9", "--duration", "0.005", "--out", d / "ref-cli",
        "--cache", d / "cache")
    assert (d / "ref" / "series.csv").read_bytes() == (d / "ref-cli" / "series.csv").read_bytes()


def test_force_warns_where_the_cli_warns(small):
    d, scene = small
    with pytest.warns(UserWarning, match="excitation.frequency_hz"):
        r = pdamp.run(scene, freq=1e6, duration=2e-6, force=True, out=d / "forced",
                      cache=d / "cache", progress=False)
    assert r.summary["steps"] > 0


def test_progress_is_called_and_a_failing_callback_stops_the_run(small):
    d, scene = small
    seen = []
    pdamp.run(scene, freq=13.0, duration=0.02, engine="fast", out=d / "p", cache=d / "cache",
              progress=lambda phase, done, total: seen.append((phase, done, total)))
    assert seen and all(phase in ("settling", "running") for phase, _, _ in seen)

    def fail(phase, done, total):
        raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        pdamp.run(scene, freq=13.0, duration=2.0, engine="fast", out=d / "f",
                  cache=d / "cache", progress=fail)
    summary = json.loads((d / "f" / "summary.json").read_text())
    assert summary["complete"] is False


def test_ctrl_c_stops_a_run_and_keeps_what_it_wrote(small, tmp_path):
    d, _ = small
    out = tmp_path / "interrupted"
    # The handler an interactive Python has: a process started in the background by a
    # non-interactive shell (as CI may be) inherits SIGINT ignored, and Python keeps that.
    script = textwrap.dedent(f"""
        import signal, sys, pdamp
        signal.signal(signal.SIGINT, signal.default_int_handler)
        try:
            pdamp.run(pdamp.Scene({SMALL!r}), freq=13.0, duration=20.0, engine="fast",
                      out={str(out)!r}, cache={str(d / 'cache')!r}, progress=False)
        except KeyboardInterrupt:
            print("interrupted")
            sys.exit(0)
        print("finished")
    """)
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    deadline = time.time() + 60
    while not (out / "series.csv").exists() or (out / "series.csv").stat().st_size < 2000:
        assert time.time() < deadline and p.poll() is None, "the run did not start"
        time.sleep(0.1)
    p.send_signal(signal.SIGINT)
    try:
        stdout, _ = p.communicate(timeout=60)
    finally:
        p.kill()
    assert stdout.strip() == "interrupted"
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] is False
    assert 0 < summary["simulated_s"] < 20.0
    lines = (out / "series.csv").read_text().splitlines()
    assert len(lines) > 3 and lines[-1].count(",") == lines[1].count(",")


def test_a_sweep_equals_the_clis_and_resumes(cli, small):
    d, scene = small
    args = ["--freqs", "10,12", "--duration", "0.1", "--engine", "fast", "--jobs", "2"]
    cli("sweep", d / "scene.toml", *args, "--no-figures", "--out", d / "sweep-cli",
        "--cache", d / "cache")
    s = pdamp.sweep(scene, freqs="10,12", duration=0.1, engine="fast", jobs=1,
                    out=d / "sweep-py", cache=d / "cache", progress=False)
    assert [o["outcome"] for o in s.outcomes] == ["done", "done"] and s.complete
    assert (d / "sweep-py" / "sweep.csv").read_bytes() == (d / "sweep-cli" / "sweep.csv").read_bytes()
    rows = s.rows
    assert list(rows["frequency_hz"]) == [10.0, 12.0]
    again = pdamp.sweep(scene, freqs="10,12", duration=0.1, engine="fast", out=d / "sweep-py",
                        cache=d / "cache", progress=False)
    assert [o["outcome"] for o in again.outcomes] == ["skipped", "skipped"]
    with pytest.raises(pdamp.OptionError) as e:
        pdamp.sweep(scene, freqs="5:1:1", out=d / "bad")
    assert e.value.option == "--freqs"
    with pytest.raises(pdamp.OptionError, match="model"):
        pdamp.sweep(scene, freqs="10", model="lumpy", out=d / "bad")


@pytest.mark.parametrize("model", ["lumped", "impact"])
def test_a_cheap_model_sweep_equals_the_clis(cli, small, model):
    # The lumped and impact models' X(f) table is the CLI's, cell for cell but the wall time.
    d, scene = small
    cli("sweep", d / "scene.toml", "--model", model, "--freqs", "6,14", "--duration", "0.5",
        "--out", d / f"{model}-cli", "--cache", d / "cache")
    s = pdamp.sweep(scene, freqs="6,14", duration=0.5, model=model, out=d / f"{model}-py",
                    cache=d / "cache", progress=False)
    assert s.complete and s.table.name == f"sweep-{model}.csv"
    ours, theirs = s.rows, _table(d / f"{model}-cli" / f"sweep-{model}.csv")
    assert set(ours) == set(theirs) and "wall_time_s" in ours
    for name in ours:
        if name != "wall_time_s":
            assert np.array_equal(ours[name], theirs[name], equal_nan=True), name
    assert list(ours["frequency_hz"]) == [6.0, 14.0] and np.all(ours["x_first_harmonic_m"] > 0)


def _table(path):
    lines = [l for l in path.read_text().splitlines() if not l.startswith("#")]
    header = lines[0].split(",")
    cells = [l.split(",") for l in lines[1:]]
    return {h: np.array([float(r[k]) if r[k] else np.nan for r in cells]) for k, h in enumerate(header)}


def test_a_runs_analysis_is_the_sweeps_of_the_same_run(small):
    d, scene = small
    kw = dict(duration=0.2, dt=1.75e-7, engine="fast", cache=d / "cache", progress=False)
    pdamp.sweep(scene, freqs="12", start="rest", out=d / "sweep-rest", **kw)
    r = pdamp.run(scene, freq=12.0, out=d / "run-12", **kw)
    saved = json.loads((d / "sweep-rest" / "f-012.000Hz" / "analysis.json").read_text())
    # A sweep started from rest runs what `run` runs, and analyses it from duration/3 on.
    assert json.loads(pdamp._native.analyse(str(r.out), None)) == saved["payload"]
    a = r.analyse()
    assert a["regime"]["kind"] == saved["payload"]["regime"]["kind"]
    assert isinstance(a["window_s"], np.ndarray)
    with pytest.raises(pdamp.SceneError):
        pdamp.Run({"complete": True}, d / "nowhere").analyse()


def test_an_estimate_costs_each_frequency(small):
    d, scene = small
    e = pdamp.estimate(scene, freqs="8,20", duration=1.0, engine="fast", jobs=1,
                       cache=d / "cache", progress=False)
    rows = e["frequencies"]
    assert [r["frequency_hz"] for r in rows] == [8.0, 20.0]
    assert all(r["auto_model"] in ("lumped", "dem") and r["dem_core_hours"] > 0 for r in rows)
    # Particle-steps are counted, not timed: 30 grains for 1 s at 1.75e-7 s.
    assert all(abs(r["particle_steps"] - 30 * 1.0 / 1.75e-7) < 1e3 for r in rows)
    assert e["dem_core_hours"] >= e["auto_core_hours"] > 0
