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
    images = [o for o in outputs if "image/png" in o.get("data", {})]
    assert len(images) == 3, "the matplotlib figure, and despin's regimes and final_omega figures"
    html = [o["data"]["text/html"] for o in outputs if "text/html" in o.get("data", {})]
    assert any("eddy_current_rotation" in h for h in html), "the polars tables"
    assert any("Campaign(" in o.get("data", {}).get("text/plain", "") for o in outputs)
    # The bar was shown in the notebook and ended at every run done.
    plain = [o.get("data", {}).get("text/plain", "") for o in outputs]
    assert any("96/96 runs" in p for p in plain), plain
    assert len(list(tmp_path.glob("despin-*"))) == 1, "the campaign went under tmp_path"
    figures = sorted(p.name for p in tmp_path.glob("despin-*/figures/*.png"))
    assert figures == ["deceleration.png", "final_omega.png", "regimes.png", "regimes_over_time.png"]
    text = "".join("".join(o.get("text", "")) for o in outputs if o.output_type == "stream")
    assert "total_nt: IGRF-14" in text and "dipole" in text, "the field at a point"


def test_the_committed_notebook_reads_with_its_outputs():
    # On a repository page a notebook shows what it holds: every code cell
    # was run and kept its outputs, the figures among them.
    nb = nbformat.read(NOTEBOOK, as_version=4)
    code = [cell for cell in nb.cells if cell.cell_type == "code"]
    assert code and all(cell.get("outputs") for cell in code), "a code cell without outputs"
    images = [o for cell in code for o in cell.outputs if "image/png" in o.get("data", {})]
    assert len(images) == 3
