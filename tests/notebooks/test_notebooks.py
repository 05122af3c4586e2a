"""Every notebook runs headless (jupytext + nbclient) on short recordings and shows its table
and figure; the study folder it writes holds the same table and figure."""

from __future__ import annotations

import base64
import struct
from pathlib import Path
from typing import Any

import jupytext
import nbformat
import pytest
from nbclient import NotebookClient

ROOT = Path(__file__).resolve().parents[2]

# notebook -> (short-run parameters, runs in the study folder, table rows expected)
CASES: dict[str, tuple[dict[str, Any], list[str], int]] = {
    "paper_fig2_stairs": ({"DURATION": 4.0}, ["stairs"], 4),
    "paper_fig2_slippery": (
        {"DURATION": 8.0, "SLIPPERY_START": 1.0},
        ["rocks_slippery", "rocks_slippery_no_camera", "rocks_slippery_no_camera_no_slip"],
        4 + 3 + 3,
    ),
    "filter_vs_smoother": (
        {"DURATION": 4.0},
        ["static", "flat_trot", "stairs_crawl", "rocks_slippery_trot", "long_trot"],
        5 * 4,
    ),
}


def _inject(nb: nbformat.NotebookNode, params: dict[str, Any]) -> None:
    """Put a cell that overrides the parameters right after the cell tagged "parameters"."""
    idx = next(i for i, c in enumerate(nb.cells) if "parameters" in c.metadata.get("tags", []))
    src = "\n".join(f"{k} = {v!r}" for k, v in params.items())
    nb.cells.insert(idx + 1, nbformat.v4.new_code_cell(src))


def _outputs(nb: nbformat.NotebookNode, mime: str) -> list[str]:
    return [
        o["data"][mime]
        for c in nb.cells
        if c.cell_type == "code"
        for o in c.get("outputs", [])
        if o.get("output_type") in ("display_data", "execute_result") and mime in o.get("data", {})
    ]


@pytest.mark.slow
@pytest.mark.parametrize("name", list(CASES))
def test_notebook_runs_and_shows_table_and_figure(name: str, tmp_path: Path) -> None:
    params, runs, n_rows = CASES[name]
    nb = jupytext.read(ROOT / "notebooks" / f"{name}.py")
    out = tmp_path / name
    _inject(nb, {**params, "OUT": str(out)})
    NotebookClient(
        nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(ROOT)}}
    ).execute()
    tables = [t for t in _outputs(nb, "text/markdown") if t.startswith("| run | estimator |")]
    assert tables, f"{name}: no table displayed"
    body = tables[-1].strip().splitlines()[2:]  # the full table is the last one shown
    assert len(body) == n_rows, f"{name}: {len(body)} table rows, expected {n_rows}"
    assert {row.split("|")[1].strip() for row in body} == set(runs), f"{name}: runs in table"
    pngs = _outputs(nb, "image/png")
    assert len(pngs) == 1, f"{name}: one figure displayed, got {len(pngs)}"
    head = base64.b64decode(pngs[0])[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n", f"{name}: displayed figure is a PNG"
    width, height = struct.unpack(">II", head[16:24])
    assert width > 600 and height > 200, f"{name}: figure {width}x{height} px is too small"
    assert (out / "figure.pdf").stat().st_size > 0 and (out / "table.csv").exists()
    assert sorted(p.name for p in (out / "runs").iterdir()) == sorted(runs), "run folders"
    if name == "paper_fig2_slippery":
        prop = next(t for t in _outputs(nb, "text/markdown") if "no_camera_no_slip" in t)
        assert len(prop.strip().splitlines()) == 2 + 2, "proprioceptive table: slip on and off"


@pytest.mark.slow
def test_notebook_runs_outside_the_repository_with_its_output_from_the_environment(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # issue 20: notebooks used to find the repository through the working directory
    elsewhere, target = tmp_path / "elsewhere", tmp_path / "target"
    elsewhere.mkdir()
    monkeypatch.setenv("MUSE_GRAPH_NOTEBOOK_OUT", str(target))
    nb = jupytext.read(ROOT / "notebooks" / "paper_fig2_stairs.py")
    _inject(nb, {"DURATION": 4.0})  # OUT left at None: the environment variable decides
    NotebookClient(
        nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(elsewhere)}}
    ).execute()
    out = target / "paper_fig2_stairs"
    assert (out / "figure.png").stat().st_size > 1000, "the study folder is where the variable says"
    assert list(elsewhere.iterdir()) == [], "nothing written into the working directory"


def test_study_out_precedence(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from muse_graph.studies import load_study, study_out

    monkeypatch.delenv("MUSE_GRAPH_NOTEBOOK_OUT", raising=False)
    assert study_out("s") == Path("results/notebooks/s"), "default under the working directory"
    monkeypatch.setenv("MUSE_GRAPH_NOTEBOOK_OUT", str(tmp_path))
    assert study_out("s") == tmp_path / "s", "the environment variable"
    assert study_out("s", "x/y") == Path("x/y"), "an explicit OUT wins"
    assert load_study("paper_fig2_stairs").run.__name__ == "run", "the study module is found"
