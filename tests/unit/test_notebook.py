"""Notebook display (issue 14 item 2): GridMap, PlanResult and Trajectory draw themselves in Jupyter
(``_repr_png_``, ``_repr_html_``), and ``examples/quickstart.ipynb`` runs from top to bottom in a real
kernel (nbclient) and is stored without outputs."""

from __future__ import annotations

import dataclasses
import io
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

import bcaco
from tests.helpers import PROJECT_ROOT

NOTEBOOK = PROJECT_ROOT / "examples" / "quickstart.ipynb"
G20 = bcaco.maps.literature("g20_classic")
PNG = b"\x89PNG\r\n\x1a\n"


def _image(data: bytes) -> np.ndarray:
    assert data.startswith(PNG)
    with Image.open(io.BytesIO(data)) as im:
        return np.asarray(im.convert("RGB"))


def test_the_objects_display_themselves():
    res = bcaco.plan(G20, (0, 0), (19, 19), planner="theta-star", collision="touch")
    grid_img, res_img = _image(G20._repr_png_()), _image(res._repr_png_())
    assert grid_img.shape[2] == 3 and res_img.shape == grid_img.shape
    assert (res_img != grid_img).any()  # the path is drawn on the map
    page = res._repr_html_()
    for text in ("theta-star", "ok", f"{res.length:.4f}", f"{res.nodes}", "data:image/png;base64,"):
        assert text in page
    assert "20 rows × 20 columns" in G20._repr_html_()
    traj = bcaco.smooth(res, G20)
    assert _image(traj._repr_png_()).size and "LQ-S" in traj._repr_html_()
    again = bcaco.plan(bcaco.GridMap(G20.occupancy.copy()), (0, 0), (19, 19), planner="theta-star",
                       collision="touch")  # fmt: skip
    assert res.grid is G20 and again.grid is not G20
    same_times = dataclasses.replace(again, time_s=res.time_s, time_to_stable_s=res.time_to_stable_s)
    assert same_times == res  # the map is not compared


def test_import_stays_light_and_trajectory_displays_however_smoothing_is_imported():
    code = (
        "import sys, bcaco\n"
        "light = not ({'matplotlib', 'bcaco.smoothing'} & set(sys.modules))\n"
        "from bcaco.smoothing import Trajectory\n"
        "bcaco.Trajectory\n"  # the lazy hook installs the display once smoothing is there
        "print(light, hasattr(Trajectory, '_repr_png_'), hasattr(bcaco.GridMap, '_repr_html_'))\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.split() == ["True", "True", "True"]


def test_the_notebook_is_stored_without_outputs():
    nbformat = pytest.importorskip("nbformat")
    nb = nbformat.read(NOTEBOOK, as_version=4)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code and all(c.outputs == [] and c.execution_count is None for c in code)


def test_the_quickstart_notebook_runs(tmp_path):
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    pytest.importorskip("ipykernel")
    nb = nbformat.read(NOTEBOOK, as_version=4)
    client = nbclient.NotebookClient(
        nb, timeout=300, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}}
    )
    client.execute()
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert not [o for c in code for o in c.outputs if o.output_type == "error"]
    grid_out, plan_out, compare_out, smooth_out, anim_out = (c.outputs for c in code)
    assert "image/png" in grid_out[0]["data"] and "text/html" in grid_out[0]["data"]
    assert "bc-aco" in plan_out[0]["data"]["text/html"] and "image/png" in plan_out[0]["data"]
    table = "".join(o.get("text", "") for o in compare_out)
    assert all(name in table for name in bcaco.PLANNERS) and "x1.0000" in table  # exact against itself
    assert "image/png" in smooth_out[0]["data"]
    player = anim_out[0]["data"]["text/html"]
    assert "anim-slider" in player and player.count("data:image/png;base64") == 20
