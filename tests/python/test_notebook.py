"""examples/notebooks/walker_stability.ipynb runs as Jupyter runs it: every cell executed in order by
nbclient in an ipykernel kernel (the interpreter running this test, with its PYTHONPATH: the module
of this build); any cell error fails the test. Skipped where nbclient, ipykernel or matplotlib is
not installed (Debian: python3-nbclient, python3-ipykernel, python3-matplotlib)."""
import base64
import time

import pytest

from conftest import SOURCE_DIR

NOTEBOOK = SOURCE_DIR / "examples" / "notebooks" / "walker_stability.ipynb"


def test_walker_stability_notebook_runs(tmp_path):
    for module in ("nbclient", "nbformat", "ipykernel", "matplotlib"):
        pytest.importorskip(module)
    import nbformat
    from nbclient import NotebookClient

    nb = nbformat.read(NOTEBOOK, as_version=4)
    assert all(not c.get("outputs") for c in nb.cells if c.cell_type == "code"), \
        "the committed notebook has outputs: clear them (they would go stale)"
    start = time.monotonic()
    # allow_errors=False: the first cell that raises stops the run with CellExecutionError.
    NotebookClient(nb, timeout=600, kernel_name="python3", allow_errors=False,
                   resources={"metadata": {"path": str(NOTEBOOK.parent)}}).execute()
    nbformat.write(nb, tmp_path / NOTEBOOK.name)  # the executed notebook, to look at after a failure
    seconds = time.monotonic() - start
    # Every section draws its figure: a PNG in the outputs of each plotting cell.
    figures = [base64.b64decode(o["data"]["image/png"]) for c in nb.cells if c.cell_type == "code"
               for o in c.get("outputs", []) if "image/png" in o.get("data", {})]
    assert len(figures) >= 5, f"{len(figures)} figures"
    assert all(f[:8] == b"\x89PNG\r\n\x1a\n" and len(f) > 5000 for f in figures)
    print(f"{NOTEBOOK.name}: {len(nb.cells)} cells, {len(figures)} figures in {seconds:.1f} s")
