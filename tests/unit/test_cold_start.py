"""Cold start (issue 12, item 6): the numba cache does not depend on where the package lives, numba's first
load does not import scipy.linalg, and ``import bcaco`` leaves smoothing for later."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import bcaco
from bcaco import _jit_cache

PROBE = """
import json, sys
import bcaco
from bcaco import _jit_cache
from bcaco.geometry import segment
loc = _jit_cache._package_locator().from_function(segment.segment_free_kernel.py_func, segment.__file__)
print(json.dumps({"dir": _jit_cache.CACHE_DIR, "path": loc.get_cache_path(), "file": segment.__file__}))
"""


def run_python(code: str, env: dict) -> str:
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    return out.stdout


def test_two_copies_of_the_package_share_one_cache(tmp_path):
    src = Path(bcaco.__file__).resolve().parent
    env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "PYTHONPATH")}
    env["XDG_CACHE_HOME"] = str(tmp_path / "cache")
    seen = []
    for clone in ("a", "b/deeper"):
        root = tmp_path / clone
        shutil.copytree(src, root / "bcaco", ignore=shutil.ignore_patterns("__pycache__"))
        env["PYTHONPATH"] = str(root)
        info = json.loads(run_python(PROBE, env))
        assert info["file"].startswith(str(root)), "the copy itself was imported"
        seen.append(info)
    assert seen[0]["dir"] == seen[1]["dir"] and seen[0]["path"] == seen[1]["path"]
    assert seen[0]["path"] == os.path.join(seen[0]["dir"], "bcaco", "geometry")
    key = Path(seen[0]["dir"]).name
    assert key == _jit_cache.cache_key(src) and key.startswith(_jit_cache.source_hash(src))


def test_first_kernel_load_skips_scipy_linalg_and_import_skips_smoothing():
    code = (
        "import sys, bcaco\n"
        "smoothing_at_import = 'bcaco.smoothing' in sys.modules\n"
        "r = bcaco.plan(bcaco.GridMap([[0, 0], [0, 0]]), (0, 0), (1, 1), planner='astar')\n"
        "import numba.np.arraymath as am\n"
        "print(smoothing_at_import, 'scipy.linalg' in sys.modules, am._HAVE_BLAS, r.length)\n"
    )
    env = {k: v for k, v in os.environ.items() if k != "BCACO_NUMBA_BLAS_PROBE"}
    assert run_python(code, env).split() == ["False", "False", "True", str(2**0.5)]
    assert bcaco.smooth is bcaco.smoothing.smooth  # still there, on first use


CLI_PROBE = """
import contextlib, io, json, sys
from bcaco.cli import main
with contextlib.redirect_stdout(io.StringIO()):
    code = main(ARGV)
print(json.dumps({"code": code, "modules": sorted(m for m in sys.modules if m.startswith("bcaco."))}))
"""


def cli_modules(argv: list[str]) -> set[str]:
    out = json.loads(run_python(f"ARGV = {argv!r}\n{CLI_PROBE}", dict(os.environ)).splitlines()[-1])
    assert out["code"] == 0
    return set(out["modules"])


#: What the benchmark, report, figure, smoothing and ROS commands bring in: none of it is needed to list the
#: planners or to plan without output options (issue 12 item 6: the CLI imported every subcommand up front).
HEAVY = ("bcaco.bench", "bcaco.viz", "bcaco.smoothing", "bcaco.maps.bags", "bcaco.ros", "bcaco.cli.bench",
         "bcaco.cli.report", "bcaco.cli.demo", "bcaco.cli.smooth_figure", "bcaco.cli.ros_node")  # fmt: skip


def test_bcaco_planners_imports_only_its_own_command():
    mods = cli_modules(["planners"])
    assert "bcaco.cli.planners" in mods and "bcaco.cli.plan" not in mods
    assert not [m for m in mods if m.startswith(HEAVY)]


def test_a_plain_bcaco_plan_skips_figures_smoothing_and_benchmarks():
    mods = cli_modules(
        ["plan", "literature:g20_classic", "--start", "0,0", "--goal", "19,19", "--planner", "astar"]
    )
    assert "bcaco.cli.plan" in mods
    assert not [m for m in mods if m.startswith(HEAVY)]


def test_help_still_lists_every_command(capsys):
    from bcaco.cli import COMMANDS, main

    assert main(["--help"]) == 0
    out = capsys.readouterr().out
    assert all(name in out for name in COMMANDS)
