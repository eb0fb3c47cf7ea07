"""The example notebook runs from top to bottom (so it never goes stale),
and draws its figure and its polars tables."""

from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

NOTEBOOK = Path(__file__).resolve().parents[2] / "examples" / "campaign.ipynb"


def test_the_example_notebook_runs_and_shows_its_results(tmp_path, monkeypatch):
    # The notebook's campaign goes to a temporary directory (out_dir=None):
    # the kernel makes it under tmp_path, which pytest cleans up.
    monkeypatch.setenv("TMPDIR", str(tmp_path))
    nb = nbformat.read(NOTEBOOK, as_version=4)
    NotebookClient(nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}}).execute()
    outputs = [o for cell in nb.cells if cell.cell_type == "code" for o in cell.get("outputs", [])]
    assert not [o for o in outputs if o.output_type == "error"]
    kinds = {k for o in outputs for k in o.get("data", {})}
    assert "image/png" in kinds, "the regimes-over-time figure"
    html = [o["data"]["text/html"] for o in outputs if "text/html" in o.get("data", {})]
    assert any("eddy_current_rotation" in h for h in html), "the polars tables"
    assert any("Campaign(" in o.get("data", {}).get("text/plain", "") for o in outputs)
    # The bar was shown in the notebook and ended at every run done.
    plain = [o.get("data", {}).get("text/plain", "") for o in outputs]
    assert any("96/96 runs" in p for p in plain), plain
    assert len(list(tmp_path.glob("despin-*"))) == 1, "the campaign went under tmp_path"
