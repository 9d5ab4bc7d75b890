"""The documentation's notebook (docs/notebooks/tour.ipynb) runs top to bottom in a real Jupyter kernel and
shows what its text promises: the results as HTML tables, the named modes, the two figures.

The docs build executes it too (mkdocs-jupyter, ``execute: true`` in mkdocs.yml); this test is the check
that does not need the site tools.  The kernel imports helidyn from this source tree.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
NOTEBOOK = ROOT / "docs" / "notebooks" / "tour.ipynb"


def _outputs(cell):
    return [o for o in cell.get("outputs", []) if o.get("output_type") in ("execute_result", "display_data")]


@pytest.mark.docs
def test_the_tour_notebook_runs_and_shows_its_results(tmp_path, monkeypatch):
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    pytest.importorskip("ipykernel")
    # the kernel is a child process: it inherits this environment
    monkeypatch.delenv("MPLBACKEND", raising=False)  # the inline backend, whose figures are outputs
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(ROOT / "src"), os.environ.get("PYTHONPATH", "")]))
    nb = nbformat.read(NOTEBOOK, as_version=4)
    assert not any(c.get("outputs") for c in nb.cells if c.cell_type == "code"), "commit the notebook without outputs"
    client = nbclient.NotebookClient(nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": tmp_path}})
    client.execute()  # a cell that raises fails here (CellExecutionError with its traceback)

    code = [c for c in nb.cells if c.cell_type == "code"]
    html = {i: o["data"]["text/html"] for i, c in enumerate(code) for o in _outputs(c) if "text/html" in o["data"]}
    text = "\n".join(o["data"].get("text/plain", "") for c in code for o in _outputs(c))
    images = [o for c in code for o in _outputs(c) if "image/png" in o["data"]]
    assert any("<caption>Helicopter AH-1G</caption>" in h for h in html.values())
    assert any("<caption>TrimResult</caption>" in h and "control lon" in h for h in html.values())
    assert any("modes</caption>" in h and "Dutch roll" in h for h in html.values())
    assert any("<caption>TimeHistory</caption>" in h and "completed" in h for h in html.values())
    assert "'power_hp'" in text and "<TrimResult trimmed: 60.0 kt, altitude 500 ft" in text
    assert len(images) == 2  # the doublet response and the Bode plot
    assert not [o for c in code for o in c.get("outputs", []) if o.get("output_type") == "error"]
    streams = "".join(o.get("text", "") for c in code for o in c.get("outputs", []) if o.get("output_type") == "stream")
    assert "Warning" not in streams and "Error" not in streams, streams[-2000:]
