"""Invariant: in Jupyter a run shows its progress as a notebook widget by default (tqdm.auto
picks it under ipykernel), and `progress=False` shows none; the run's result is the same
either way. Catches: progress that only works in a terminal (text bars written to a
notebook's stderr), a bar that cannot be turned off, progress that changes the run.

Needs nbclient, ipykernel, ipywidgets and tqdm (the CI installs them); skipped without."""

import textwrap

import pytest

nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")
pytest.importorskip("ipykernel")
pytest.importorskip("ipywidgets")
pytest.importorskip("tqdm")

WIDGET = "application/vnd.jupyter.widget-view+json"


def outputs(tmp_path, progress):
    code = textwrap.dedent(f"""
        import pdamp
        r = pdamp.run(pdamp.Scene({{"particles": {{"count": 30}}}}), freq=13.0, duration=0.01,
                      engine="fast", out={str(tmp_path / f"run-{progress}")!r},
                      cache={str(tmp_path / "cache")!r}{", progress=False" if progress == "off" else ""})
        print("complete", r.complete, len(r.series["t"]))
    """)
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(code)])
    nbclient.NotebookClient(nb, timeout=600, kernel_name="python3").execute()
    return nb.cells[0].outputs


def test_a_run_in_jupyter_shows_a_widget_and_progress_false_none(tmp_path):
    shown = outputs(tmp_path, "default")
    widgets = [o for o in shown if WIDGET in o.get("data", {})]
    stderr = "".join(o.get("text", "") for o in shown if o.get("name") == "stderr")
    assert widgets, shown
    assert "it/s" not in stderr and "step/s" not in stderr, stderr
    quiet = outputs(tmp_path, "off")
    assert not [o for o in quiet if WIDGET in o.get("data", {})], quiet
    said = [o["text"] for o in shown + quiet if o.get("name") == "stdout"]
    assert len(said) == 2 and said[0] == said[1] and said[0].startswith("complete True"), said
