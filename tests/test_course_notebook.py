"""The intro notebook runs top to bottom (small budgets) and shows what it promises."""

from __future__ import annotations

import os
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

NOTEBOOK = Path(__file__).resolve().parents[1] / "course" / "intro.ipynb"


@pytest.mark.slow
def test_intro_notebook_executes_and_shows_video_figure_and_curve(monkeypatch, tmp_path) -> None:
    root = str(NOTEBOOK.parents[1])
    monkeypatch.setenv("AIBO_NOTEBOOK_QUICK", "1")
    monkeypatch.setenv(
        "PYTHONPATH", os.pathsep.join(filter(None, [root, os.environ.get("PYTHONPATH")]))
    )
    notebook = nbformat.read(NOTEBOOK, as_version=4)
    assert all(not cell.get("outputs") for cell in notebook.cells if cell.cell_type == "code")
    NotebookClient(
        notebook,
        timeout=600,
        kernel_name="python3",
        resources={"metadata": {"path": str(tmp_path)}},
    ).execute()
    outputs = [o for cell in notebook.cells if cell.cell_type == "code" for o in cell.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    text = "".join(o.get("text", "") for o in outputs)
    assert "quick run" in text and "reached the ball" in text
    html = "".join(o.get("data", {}).get("text/html", "") for o in outputs)
    assert "data:video/mp4;base64," in html or "data:image/gif;base64," in html
    images = [o for o in outputs if "image/png" in o.get("data", {})]
    assert len(images) == 2  # figure 6 and the learning curve
    assert "Evaluation of 2 episodes" in text
    # The copied template, graded in the sandbox: every check names its TODO.
    assert (tmp_path / "a1" / "submission.py").is_file()
    assert "Total: 0/10 points" in text and "TODO(1a)" in text and "TODO(1b)" in text
