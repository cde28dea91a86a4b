"""Invariant: bad input across the boundary is a Python exception naming what is wrong —
never a crash, never a number. Arrays that are not contiguous 1-D float64 arrays of finite
values are a TypeError or ValueError naming the argument; the library's errors arrive as the
class of their kind (pdamp.SceneError is a ValueError with the key, …) with the CLI's message.
Catches: an unchecked strided or 2-D view read as flat memory, NaN passed into a method,
errors flattened to one class, a message that differs from the command line's."""

import numpy as np
import pytest

import pdamp

GOOD = np.sin(0.05 * np.arange(2000))

METHODS = {
    "mutual": lambda x: pdamp.mutual(x),
    "fnn": lambda x: pdamp.fnn(x, threads=1),
    "lyapunov": lambda x: pdamp.lyapunov(x, threads=1),
    "embed": lambda x: pdamp.embed(x),
    "spectrum": lambda x: pdamp.spectrum(x, 0.01),
    "amplitude": lambda x: pdamp.amplitude(0.01 * np.arange(len(GOOD)), x, 1.0),
}


@pytest.mark.parametrize("method", sorted(METHODS))
def test_bad_arrays_are_named_errors(method):
    call = METHODS[method]
    with_nan = GOOD.copy()
    with_nan[11] = np.nan
    with pytest.raises(ValueError, match=r"\[11\] is NaN"):
        call(with_nan)
    with pytest.raises(TypeError, match="float64 array is needed, got dtype int64"):
        call(np.arange(2000))
    with pytest.raises(TypeError, match="float64 array is needed, got dtype float32"):
        call(GOOD.astype(np.float32))
    with pytest.raises(ValueError, match="not contiguous"):
        call(np.repeat(GOOD, 2)[::2])
    with pytest.raises(ValueError, match=r"1-D array is needed, got one of shape \[2, 1000\]"):
        call(GOOD.reshape(2, 1000))
    with pytest.raises(TypeError, match="got str"):
        call("not an array")


def test_a_short_series_is_an_analysis_error_with_its_numbers():
    with pytest.raises(pdamp.AnalysisError) as e:
        pdamp.mutual(GOOD[:5])
    assert isinstance(e.value, ValueError) and isinstance(e.value, pdamp.PdampError)
    assert (e.value.needed, e.value.got) == (22, 5)
    assert str(e.value) == "mutual information up to delay 20 needs at least 22 points, the series has 5"


def test_a_constant_series_is_refused():
    with pytest.raises(pdamp.AnalysisError):
        pdamp.mutual(np.full(1000, 0.25))


def test_bad_choices_name_the_argument():
    with pytest.raises(ValueError, match="window"):
        pdamp.spectrum(GOOD, 0.01, window="hamming")
    with pytest.raises(ValueError, match="weighting"):
        pdamp.frf_fit(np.linspace(1, 20, 10), np.ones(10), weighting="l1")
    with pytest.raises(pdamp.OptionError) as e:
        pdamp.run(record="everything")
    assert e.value.option == "record"


def test_scene_errors_keep_their_key_line_and_path(tmp_path):
    with pytest.raises(pdamp.SceneError) as e:
        pdamp.Scene({"run": {"dt_s": -1.0}})
    assert isinstance(e.value, ValueError)
    assert (e.value.key, e.value.value) == ("run.dt_s", "-1")
    assert str(e.value) == "scene key `run.dt_s` = -1: must be a finite number > 0"
    with pytest.raises(pdamp.SceneError, match="unknown field `dt`"):
        pdamp.Scene({"run": {"dt": 1e-7}})
    bad = tmp_path / "bad.toml"
    bad.write_text("[particles]\ncount = 250\nradius_m = = 3\n")
    with pytest.raises(pdamp.SceneError) as e:
        pdamp.Scene(bad)
    assert (e.value.line, e.value.column) == (3, 12), str(e.value)
    with pytest.raises(pdamp.SceneError) as e:
        pdamp.Scene(tmp_path / "missing.toml")
    assert e.value.path == str(tmp_path / "missing.toml")


def test_a_scene_the_cli_refuses_is_refused_with_its_message(cli):
    out = cli("run", "--freq", "1e9", "--duration", "0.001", check=False)
    assert out.returncode == 2
    with pytest.raises(pdamp.SceneError) as e:
        pdamp.run(freq=1e9, duration=0.001)
    assert e.value.key == "excitation.frequency_hz"
    assert str(e.value) in out.stderr
