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
