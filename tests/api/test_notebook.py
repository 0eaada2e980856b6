"""examples/quickstart.ipynb executes top to bottom in a real Jupyter kernel of this interpreter."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

from .conftest import REPO

NOTEBOOK = REPO / "examples" / "quickstart.ipynb"


def test_notebook_is_stored_without_outputs() -> None:
    nb = json.loads(NOTEBOOK.read_text())
    code = [c for c in nb["cells"] if c["cell_type"] == "code"]
    assert len(code) >= 8
    assert all(c["outputs"] == [] and c["execution_count"] is None for c in code)


@pytest.mark.slow
@pytest.mark.timeout(600)
def test_notebook_runs_without_error(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    # a kernelspec of this very interpreter, found first: a python3 kernel installed elsewhere
    # on the machine must not run the notebook with another environment
    spec = tmp_path / "kernels" / "cosim-test"
    spec.mkdir(parents=True)
    (spec / "kernel.json").write_text(json.dumps({
        "argv": [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"],
        "display_name": "cosim tests", "language": "python"}))
    monkeypatch.setenv("JUPYTER_PATH", str(tmp_path))
    nb = nbformat.read(NOTEBOOK, as_version=4)
    client = nbclient.NotebookClient(nb, kernel_name="cosim-test", timeout=300,
                                     resources={"metadata": {"path": str(NOTEBOOK.parent)}})
    client.execute()  # raises CellExecutionError naming the cell if any cell raises
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    shown = [o for o in outputs if o.output_type in ("execute_result", "display_data")]
    assert any("image/png" in o.data for o in shown), "the figures were not displayed"
    assert any("msd-lqr" in o.data.get("text/html", "") for o in shown), "Results did not display itself"
