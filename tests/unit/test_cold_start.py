"""Cold start (issue 12, item 6): the numba cache does not depend on where the package lives, numba's first
load does not import scipy.linalg, ``import bcaco`` leaves smoothing for later, and neither ``import bcaco``
nor listing the planners, the help texts or an argument error load numba (or scipy, matplotlib, yaml, PIL);
``bcaco plan`` loads the kernel modules of the planners it runs, no others."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import bcaco
from bcaco import _jit_cache

PROBE = """
import json, sys
import numpy as np
import bcaco
from bcaco import _jit_cache
from bcaco.geometry import segment
loc = _jit_cache._package_locator().from_function(segment.segment_free_kernel.py_func, segment.__file__)
assert segment.segment_free(np.zeros((3, 3), dtype=bool), (0, 0), (2, 1))
stats = segment.segment_free_kernel.stats
print(json.dumps({"dir": _jit_cache.CACHE_DIR, "path": loc.get_cache_path(), "file": segment.__file__,
                  "kernel_path": stats.cache_path, "hits": sum(stats.cache_hits.values()),
                  "misses": sum(stats.cache_misses.values())}))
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
    assert seen[0]["kernel_path"] == seen[0]["path"]  # the kernel itself was decorated with bcaco's locator
    # the first copy compiled the kernel into the fresh cache, the second one loaded it from there
    assert (seen[0]["hits"], seen[0]["misses"]) == (0, 1) and (seen[1]["hits"], seen[1]["misses"]) == (1, 0)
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


#: What the listing and help commands, and ``import bcaco``, must not import (issue 12 item 6): numba alone
#: takes about a second to import, and the others are for figures, smoothing, YAML maps and images.
NOT_FOR_LISTINGS = ("numba", "llvmlite", "scipy", "matplotlib", "yaml", "PIL")

LISTING_PROBE = """
import contextlib, io, json, sys
import bcaco
from bcaco.cli import main
seen = {"import bcaco": sorted(m for m in NOT if m in sys.modules)}
for argv in ARGVS:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(argv)
    seen[" ".join(argv)] = [code, err.getvalue(), sorted(m for m in NOT if m in sys.modules)]
print(json.dumps(seen))
"""

LISTINGS = {  # argv -> exit code
    ("planners",): 0,
    ("planners", "--json"): 0,
    ("--help",): 0,
    ("plan", "--help"): 0,
    ("plan", "literature:g20_classic", "--start", "0,0"): 2,  # no --goal
    ("plan", "literature:g20_classic", "--start", "0,0", "--goal", "19,19", "--planner", "nope"): 2,
    ("plan", "literature:g20_classic", "--start", "0,0", "--goal", "19,19", "--param", "ants=0"): 2,
}


def test_listings_help_and_argument_errors_load_no_numba():
    code = f"NOT = {NOT_FOR_LISTINGS!r}\nARGVS = {[list(a) for a in LISTINGS]!r}\n{LISTING_PROBE}"
    seen = json.loads(run_python(code, dict(os.environ)).splitlines()[-1])
    assert seen.pop("import bcaco") == []
    for argv, expected in LISTINGS.items():
        exit_code, err, loaded = seen[" ".join(argv)]
        assert exit_code == expected, (argv, err)
        assert (err.startswith("error: ") and err.count("\n") == 1) if expected == 2 else err == ""
        assert loaded == [], f"bcaco {' '.join(argv)} imported {loaded}"


NUMBA_PROBE = """
import json, sys
import bcaco
from bcaco import _jit_cache
before = ["numba" in sys.modules, _jit_cache.CACHE_DIR]
import numba
from numba.core import caching, config
print(json.dumps({"before": before, "dir": _jit_cache.CACHE_DIR, "numba_dir": config.CACHE_DIR,
                  "current": _jit_cache.current_cache_dir(),
                  "locator": caching.CacheImpl._locator_classes[0].__name__}))
"""


def test_importing_numba_sets_up_bcacos_cache(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["XDG_CACHE_HOME"] = str(tmp_path)
    info = json.loads(run_python(NUMBA_PROBE, env).splitlines()[-1])
    assert info["before"] == [False, None]  # nothing configured while numba is not loaded
    folder = str(tmp_path / "bcaco" / "numba" / _jit_cache.cache_key(Path(bcaco.__file__).resolve().parent))
    assert info["dir"] == info["numba_dir"] == info["current"] == folder
    assert info["locator"] == "PackageCacheLocator"


LOAD_PROBE = """
import json, sys
import numpy as np
import bcaco
r = bcaco.plan(bcaco.maps.literature("g20_classic"), (0, 0), (19, 19), planner="astar", collision="touch")
from bcaco.geometry import graph
import numba.core.entrypoints as entrypoints
kernel = graph._label.stats  # the components' kernel, which every plan loads first
seen = {"length": r.length, "hits": sum(kernel.cache_hits.values()),
        "misses": sum(kernel.cache_misses.values()),
        "registries": REGISTRY in sys.modules, "extensions": entrypoints._already_initialized}
import numba  # a function of the user's, compiled after bcaco's kernels were loaded

@numba.njit
def user(a):
    return np.sum(a) + len(str(a.shape[0]))

seen["user"] = float(user(np.arange(4.0)))
seen["after"] = [REGISTRY in sys.modules, entrypoints._already_initialized]
seen["numpy.ma"] = "numpy.ma" in sys.modules
seen["typeof"] = str(numba.typeof(np.zeros((2, 3), dtype=np.float32)[:, ::2]))
try:  # a masked array is refused as numba does (importing numpy.ma)
    numba.typeof(np.ma.masked_array([1.0]))
except numba.core.errors.NumbaTypeError as exc:
    seen["masked"] = str(exc)
print(json.dumps(seen))
"""
#: A module of numba's that only its full target refresh imports (not loading compiled code).
REGISTRY = "numba.np.polynomial.polynomial_functions"


@pytest.mark.parametrize("deferred", [True, False])
def test_bcacos_cached_kernels_load_without_numbas_refresh(deferred):
    env = {k: v for k, v in os.environ.items() if k != "BCACO_NUMBA_FULL_LOAD"}
    if not deferred:
        env["BCACO_NUMBA_FULL_LOAD"] = "1"
    run_python(LOAD_PROBE.replace("REGISTRY", repr(REGISTRY)), env)  # fills the cache if it is cold
    seen = json.loads(run_python(LOAD_PROBE.replace("REGISTRY", repr(REGISTRY)), env).splitlines()[-1])
    assert seen["length"] == 34.38477631085024 and (seen["hits"], seen["misses"]) == (1, 0)
    assert [seen["registries"], seen["extensions"]] == [not deferred, not deferred]
    assert seen["user"] == 7.0 and seen["after"] == [True, True]  # compiling refreshes and scans as usual
    # typing bcaco's and the user's arrays did not import numpy.ma, and gave numba's types
    assert seen["numpy.ma"] is not deferred and seen["typeof"] == "array(float32, 2d, A)"
    assert seen["masked"] == "Unsupported array type: numpy.ma.MaskedArray."


FIRST_LOAD_PROBE = """
import json, sys
import numpy as np
import bcaco
from numba.core import codegen, environment
finalized = []  # the libraries this process compiles (loaded ones are not finalized)
finalize = codegen.CPUCodeLibrary.finalize
codegen.CPUCodeLibrary.finalize = lambda self: finalized.append(self.name) or finalize(self)
from bcaco.geometry import graph, segment
labels = graph.components(np.array([[0, 1, 0], [0, 1, 0], [0, 0, 1]], dtype=bool))
library = graph._label.overloads[graph._label.signatures[0]].library
seen = {"labels": labels.tolist(), "finalized": list(finalized),
        "arrayobj": "numba.np.arrayobj" in sys.modules,
        "bitcode_parsed": library._shared_module is not None}
import numba  # a function of the user's, linked against a kernel of bcaco's loaded from the cache

@numba.njit
def user(occ, diagonal):
    out = np.zeros(2)
    out[0] = segment.segment_free_kernel(occ, 0, 0, 2, 1, 0)
    out[1] = graph._label(occ, diagonal)[2, 2]
    return out

seen["user"] = user(np.zeros((3, 3), dtype=bool), False).tolist()
seen["bitcode_after"] = library._shared_module is not None
envs = [e for e in list(environment.Environment._memo.values()) if "arrayobj" in e.env_name]
arrayobj = sys.modules["numba.np.arrayobj"].__dict__
seen["arrayobj_envs"] = bool(envs) and all(e.globals is arrayobj for e in envs)
print(json.dumps(seen))
"""


def test_first_loads_reuse_the_runtime_and_skip_imports_and_bitcode(tmp_path):
    """A fresh cache: the first process compiles the kernel and numba's runtime module (both stored), the
    second loads both (and lists the kernel's symbols), the third also leaves the kernel's bitcode unparsed
    until a user's function links against it; numba's array module is imported only for that compilation,
    and the environments loaded before it then hold that module's globals."""
    env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "BCACO_NUMBA_FULL_LOAD")}
    env["XDG_CACHE_HOME"] = str(tmp_path)
    runs = [json.loads(run_python(FIRST_LOAD_PROBE, env).splitlines()[-1]) for _ in range(3)]
    labels = [[1, 0, 2], [1, 0, 2], [1, 1, 0]]
    assert all(r["labels"] == labels and r["user"] == [1.0, 1.0] for r in runs)
    assert "nrt" in runs[0]["finalized"] and "nrt" not in runs[1]["finalized"]
    assert runs[1]["finalized"] == runs[2]["finalized"] == []  # nothing compiled before the user's function
    folder = tmp_path / "bcaco" / "numba" / _jit_cache.cache_key(Path(bcaco.__file__).resolve().parent)
    assert len(list(folder.glob("nrt-*.nbc"))) == 1 and list((folder / "symbols").glob("*.json"))
    assert [r["bitcode_parsed"] for r in runs[1:]] == [True, False] and runs[2]["bitcode_after"]
    assert [r["arrayobj"] for r in runs[1:]] == [False, False] and all(r["arrayobj_envs"] for r in runs[1:])
    for damaged in [*folder.glob("nrt-*.nbc"), *(folder / "symbols").glob("*.json")]:
        damaged.write_bytes(b"\x80")  # unreadable: compiled and parsed again, as numba does
    again = json.loads(run_python(FIRST_LOAD_PROBE, env).splitlines()[-1])
    assert again["labels"] == labels and again["user"] == [1.0, 1.0] and again["finalized"] == ["nrt"]
    assert again["bitcode_parsed"]


KERNEL_MODULES = ("bcaco.geometry.segment", "bcaco.geometry.graph", "bcaco.geometry.candidates",
                  "bcaco.geometry.polyline", "bcaco.planners._search", "bcaco.planners._grid",
                  "bcaco.planners.aco_core", "bcaco.planners.bcaco_walk",
                  "bcaco.smoothing.trajectory")  # fmt: skip


@pytest.mark.parametrize(
    "planner, kernels",
    [
        (
            "astar",
            {
                "bcaco.geometry.segment",
                "bcaco.geometry.graph",
                "bcaco.planners._search",
                "bcaco.planners._grid",
            },
        ),
        # bc-aco, and astar as the reference its length is compared with
        ("bc-aco", set(KERNEL_MODULES) - {"bcaco.geometry.polyline", "bcaco.smoothing.trajectory"}),
    ],
)
def test_plan_loads_the_kernels_of_its_planners_only(planner, kernels):
    argv = ["plan", "literature:g20_classic", "--start", "0,0", "--goal", "19,19", "--planner", planner]
    mods = cli_modules([*argv, "--seed", "1"])
    assert {m for m in mods if m in KERNEL_MODULES} == kernels


def test_help_still_lists_every_command(capsys):
    from bcaco.cli import COMMANDS, main

    assert main(["--help"]) == 0
    out = capsys.readouterr().out
    assert all(name in out for name in COMMANDS)
