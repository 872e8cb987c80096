"""The ``bcaco`` command line: exit codes, one-line errors, JSON output, plots, listings, demo.

Runs ``bcaco.cli.main`` in-process (fast); one subprocess proves ``python -m bcaco plan`` works.
Maps are written to ``tmp_path`` or bundled (``literature:``); two test-only planners (one that always
fails, one that crashes) are put into the registry for the duration of each test only.
"""

from __future__ import annotations

import io
import json
import math
import os
import shlex
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

import bcaco
from bcaco.cli.plan import format_summary
from bcaco.planners.base import PLANNERS, Planner
from bcaco.planners.params import Params, param
from bcaco.planners.result import make_result
from bcaco.results import EXTRA_KEYS, SCHEMA_KEYS
from tests.helpers import assert_input_error
from tests.helpers import run_cli as run

WALL = "0 1 0\n0 1 0\n0 1 0\n"  # goal column 2 is cut off from column 0
OPEN = "0 0 0 0\n0 1 1 0\n0 0 0 0\n"


# -- test-only planners ---------------------------------------------------------------------------------


@dataclass(frozen=True)
class _FailParams(Params):
    iterations: int = param(3, help="number of iterations", low=1)
    ants: int = param(2, help="ants per iteration", low=1)


class _FailingPlanner(Planner):
    """A stochastic planner that never finds a path (status failed)."""

    name = "test-fail"
    Params = _FailParams
    summary = "test only: never finds a path"
    stochastic = True

    def solve(self, problem, rng, callback=None, run=None):
        k = self.params.iterations
        return make_result(
            self, problem, None, [math.inf] * k, [0.0] * k, 0.0, message="all ants died", run=run
        )


@dataclass(frozen=True)
class _CrashParams(Params):
    pass


class _CrashingPlanner(Planner):
    name = "test-crash"
    Params = _CrashParams
    summary = "test only: raises"

    def solve(self, problem, rng, callback=None, run=None):
        raise RuntimeError("boom\nsecond line")


@pytest.fixture
def test_planners(monkeypatch):
    for cls in (_FailingPlanner, _CrashingPlanner):
        cls.Params._planner = cls.name
        monkeypatch.setitem(PLANNERS, cls.name, cls)


def needs(*names):
    missing = [n for n in names if n not in PLANNERS]
    return pytest.mark.skipif(bool(missing), reason=f"planner(s) not registered: {missing}")


# -- helpers -----------------------------------------------------------------------------------------------

MAP20 = "literature:g20_classic --start 0,0 --goal 19,19"


def write(tmp_path, name, text) -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


# -- bad input: exit 2, one line naming the problem ------------------------------------------------------


def test_missing_map_file_names_the_path(capsys, tmp_path):
    missing = tmp_path / "no_such_map.txt"
    code, out, err = run(capsys, "plan", missing, "--start 0,0 --goal 1,1 --planner astar")
    assert_input_error(code, err, str(missing), "not found")
    assert out == ""


def test_ragged_rows_name_the_line(capsys, tmp_path):
    path = write(tmp_path, "ragged.txt", "0 0 0\n0 0 0\n0 0\n")
    code, _, err = run(capsys, "plan", path, "--start 0,0 --goal 1,1 --planner astar")
    assert_input_error(code, err, str(path), "line 3", "ragged")


def test_empty_map(capsys, tmp_path):
    path = write(tmp_path, "empty.txt", "\n\n")
    code, _, err = run(capsys, "plan", path, "--start 0,0 --goal 0,0 --planner astar")
    assert_input_error(code, err, str(path), "empty")


def test_unknown_extension(capsys, tmp_path):
    path = write(tmp_path, "grid.xyz", "0 0\n")
    code, _, err = run(capsys, "plan", path, "--start 0,0 --goal 0,0 --planner astar")
    assert_input_error(code, err, str(path), ".xyz", ".txt")


def test_unknown_literature_map_lists_bundled(capsys):
    code, _, err = run(capsys, "plan literature:nope --start 0,0 --goal 0,0 --planner astar")
    assert_input_error(code, err, "'nope'", "g20_classic")


@pytest.mark.parametrize("value", ["3", "a,b", "1,2,3", "1.5,2"])
def test_malformed_start_names_option_and_value(capsys, tmp_path, value):
    path = write(tmp_path, "open.txt", OPEN)
    code, out, err = run(capsys, "plan", path, f"--start={value} --goal 0,0 --planner astar")
    assert_input_error(code, err, "--start", repr(value))
    assert "usage:" not in err and out == ""


def test_start_outside_map(capsys, tmp_path):
    path = write(tmp_path, "open.txt", OPEN)
    code, _, err = run(capsys, "plan", path, "--start 5,7 --goal 0,0 --planner astar")
    assert_input_error(code, err, "start", "5,7", "outside", "4x3 map")


def test_goal_on_obstacle(capsys, tmp_path):
    path = write(tmp_path, "open.txt", OPEN)
    code, _, err = run(capsys, "plan", path, "--start 0,0 --goal 1,1 --planner astar")
    assert_input_error(code, err, "goal", "1,1", "obstacle")


def test_start_on_obstacle(capsys, tmp_path):
    path = write(tmp_path, "open.txt", OPEN)
    code, _, err = run(capsys, "plan", path, "--start 1,2 --goal 0,0 --planner astar")
    assert_input_error(code, err, "start", "1,2", "obstacle")


def test_unknown_planner_lists_every_planner(capsys, tmp_path):
    path = write(tmp_path, "open.txt", OPEN)
    code, _, err = run(capsys, "plan", path, "--start 0,0 --goal 0,3 --planner dijkstra9")
    assert_input_error(code, err, "'dijkstra9'", *PLANNERS)


def test_unknown_parameter_names_it_and_the_valid_ones(capsys, tmp_path, test_planners):
    path = write(tmp_path, "open.txt", OPEN)
    code, _, err = run(capsys, "plan", path, "--start 0,0 --goal 0,3 --planner test-fail --param antz=3")
    assert_input_error(code, err, "'antz'", "iterations", "ants")


def test_plan_keyword_is_not_a_parameter(capsys, tmp_path, test_planners):
    """``--param seed=1`` must not reach ``plan(seed=...)`` as a duplicate keyword (a TypeError)."""
    path = write(tmp_path, "open.txt", OPEN)
    code, _, err = run(capsys, "plan", path, "--start 0,0 --goal 0,3 --planner test-fail --param seed=1")
    assert_input_error(code, err, "'seed'", "iterations")


@pytest.mark.parametrize(
    "item, fragments",
    [("iterations=abc", ("iterations", "integer", "'abc'")), ("ants=0", ("ants", "range", "[1, inf)"))],
)
def test_bad_parameter_value(capsys, tmp_path, test_planners, item, fragments):
    path = write(tmp_path, "open.txt", OPEN)
    code, _, err = run(capsys, "plan", path, f"--start 0,0 --goal 0,3 --planner test-fail --param {item}")
    assert_input_error(code, err, *fragments)


@needs("bc-aco")
@pytest.mark.parametrize("item, fragment", [("iterations=abc", "integer"), ("ants=0", "range")])
def test_bad_bcaco_parameter(capsys, item, fragment):
    code, _, err = run(capsys, f"plan {MAP20} --param {item}")
    assert_input_error(code, err, "bc-aco", item.split("=")[0], fragment)


def test_malformed_param(capsys, tmp_path):
    path = write(tmp_path, "open.txt", OPEN)
    code, _, err = run(capsys, "plan", path, "--start 0,0 --goal 0,3 --param iterations")
    assert_input_error(code, err, "--param", "'iterations'", "KEY=VALUE")


def test_duplicate_param(capsys, tmp_path):
    path = write(tmp_path, "open.txt", OPEN)
    code, _, err = run(capsys, "plan", path, "--start 0,0 --goal 0,3 --param ants=2 --param ants=3")
    assert_input_error(code, err, "ants", "given twice")


@needs("bc-aco")
def test_memory_limit_is_bad_input(capsys):
    code, _, err = run(capsys, f"plan {MAP20} --memory-limit 0.01")
    assert_input_error(code, err, "memory limit")


@pytest.mark.parametrize(
    "argv, fragment",
    [
        ("plan m.txt --goal 0,0", "--start"),
        ("plan m.txt --start 0,0 --goal 0,0 --collision loose", "--collision"),
        ("plan m.txt --start 0,0 --goal 0,0 --seed -2", "--seed"),
        ("plan m.txt --start 0,0 --goal 0,0 --smooth cubic", "--smooth"),
        ("plan m.txt --start 0,0 --goal 0,0 --memory-limit lots", "--memory-limit"),
        ("frobnicate", "frobnicate"),
        ("", "COMMAND"),
    ],
)
def test_usage_errors_exit_2_in_one_line(capsys, argv, fragment):
    code, _, err = run(capsys, argv)
    assert_input_error(code, err, fragment)


def test_unwritable_json_path_fails_before_planning(capsys, tmp_path):
    path = write(tmp_path, "open.txt", OPEN)
    target = tmp_path / "missing_dir" / "r.json"
    code, _, err = run(capsys, "plan", path, "--start 0,0 --goal 0,3 --planner astar --json", target)
    assert_input_error(code, err, str(target.parent))


def test_unknown_plot_format(capsys, tmp_path):
    path = write(tmp_path, "open.txt", OPEN)
    target = tmp_path / "fig.nope"
    code, _, err = run(capsys, "plan", path, "--start 0,0 --goal 0,3 --planner astar --plot", target)
    assert_input_error(code, err, str(target), ".png")


# -- outcomes: 0, 3, 1 -----------------------------------------------------------------------------------


@needs("astar")
def test_disconnected_goal_exits_3_and_writes_json(capsys, tmp_path):
    path = write(tmp_path, "wall.txt", WALL)
    out_json = tmp_path / "r.json"
    code, out, err = run(capsys, "plan", path, "--start 0,0 --goal 2,2 --planner astar --json", out_json)
    assert code == 3
    data = json.loads(out_json.read_text())
    assert data["status"] == "no_path" and data["path"] == [] and data["length"] is None
    assert "no_path" in out and "connected" in out
    assert err.startswith("no path:") and err.count("\n") == 1


@needs("astar")
def test_disconnected_goal_json_to_stdout(capsys, tmp_path):
    path = write(tmp_path, "wall.txt", WALL)
    code, out, _ = run(capsys, "plan", path, "--start 0,0 --goal 2,2 --planner astar --json -")
    assert code == 3
    assert json.loads(out)["status"] == "no_path"


@needs("astar")
def test_start_equals_goal(capsys, tmp_path):
    path = write(tmp_path, "open.txt", OPEN)
    code, out, _ = run(capsys, "plan", path, "--start 2,1 --goal 2,1 --planner astar --json -")
    assert code == 0
    data = json.loads(out)
    assert data["path"] == [[2, 1]] and data["length"] == 0.0 and data["nodes"] == 1


def test_failed_run_exits_1_with_advice(capsys, tmp_path, test_planners):
    path = write(tmp_path, "open.txt", OPEN)
    out_json = tmp_path / "r.json"
    code, out, err = run(
        capsys, "plan", path, "--start 0,0 --goal 2,3 --planner test-fail --seed 7 --json", out_json
    )
    assert code == 1
    assert err.startswith("error: ") and err.count("\n") == 1
    assert "iterations" in err and "seed" in err
    data = json.loads(out_json.read_text())
    assert data["status"] == "failed" and data["seed"] == 7 and data["length"] is None
    assert "failed" in out


def test_internal_error_is_one_line_without_traceback(capsys, tmp_path, test_planners, monkeypatch):
    monkeypatch.delenv("BCACO_DEBUG", raising=False)
    path = write(tmp_path, "open.txt", OPEN)
    code, out, err = run(capsys, "plan", path, "--start 0,0 --goal 2,3 --planner test-crash")
    assert code == 1
    assert err.startswith("error: internal error: ") and err.count("\n") == 1
    assert "RuntimeError" in err and "boom" in err and "Traceback" not in err


def test_internal_error_traceback_with_debug(capsys, tmp_path, test_planners, monkeypatch):
    monkeypatch.setenv("BCACO_DEBUG", "1")
    path = write(tmp_path, "open.txt", OPEN)
    code, _, err = run(capsys, "plan", path, "--start 0,0 --goal 2,3 --planner test-crash")
    assert code == 1
    assert "Traceback" in err and err.rstrip().splitlines()[-1].startswith("error: internal error: ")


# -- output ----------------------------------------------------------------------------------------------


@needs("astar")
def test_json_stdout_has_exactly_the_schema(capsys):
    code, out, err = run(capsys, f"plan {MAP20} --planner astar --collision touch --json -")
    assert code == 0, err
    data = json.loads(out)  # nothing but the JSON on stdout
    assert set(SCHEMA_KEYS) <= set(data) <= set(SCHEMA_KEYS) | set(EXTRA_KEYS)
    assert list(data)[: len(SCHEMA_KEYS)] == list(SCHEMA_KEYS)
    assert data["planner"] == "astar" and data["status"] == "ok" and data["collision"] == "touch"
    assert data["start"] == [0, 0] and data["goal"] == [19, 19]
    assert data["path"][0] == [0, 0] and data["path"][-1] == [19, 19]
    assert data["length"] == pytest.approx(34.3848, abs=1e-4)
    assert data["nodes"] == len(data["path"]) and data["smoothed"] is None and data["length_m"] is None


@needs("bc-aco")
def test_bcaco_json_file_and_summary(capsys, tmp_path):
    out_json = tmp_path / "r.json"
    code, out, err = run(
        capsys, f"plan {MAP20} --collision touch --seed 0 --param iterations=10 --json", out_json
    )
    assert code == 0, err
    data = json.loads(out_json.read_text())
    assert data["planner"] == "bc-aco" and data["seed"] == 0 and data["params"]["iterations"] == 10
    assert data["iterations"] == len(data["history"]) and 1 <= data["stable_iteration"] <= 10
    for key in ("bc-aco", "ok", "length", "nodes", "stable iteration", "time_s", "(0,0)", "(19,19)"):
        assert key in out, key
    assert f"{data['length']:.4f}" in out and str(out_json) in out


@needs("astar")
def test_summary_reports_metres_when_the_map_has_a_resolution():
    grid = bcaco.GridMap([[0, 0, 0], [0, 0, 0]], resolution=0.05, name="metric")
    result = bcaco.plan(grid, (0, 0), (1, 2), planner="astar")
    text = format_summary(result, grid)
    assert f"({result.length * 0.05:.3f} m)" in text
    assert "metric 3x2" in text  # width x height


@needs("astar")
def test_plot_writes_png(capsys, tmp_path):
    fig = tmp_path / "fig.png"
    code, out, err = run(capsys, f"plan {MAP20} --planner astar --plot", fig)
    assert code == 0, err
    data = fig.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 1024
    assert str(fig) in out


def test_help_exits_0(capsys):
    code, out, _ = run(capsys, "plan --help")
    assert code == 0
    options = "--start --goal --planner --seed --collision --param --smooth --json --plot --memory-limit"
    for opt in [*options.split(), "literature:"]:
        assert opt in out


def test_every_exit_code_is_in_the_help_and_the_readme(capsys):
    from bcaco.cli import common

    codes = sorted(v for k, v in vars(common).items() if k.startswith("EXIT_"))
    assert codes == [0, 1, 2, 3, 4, 5, 130]
    code, out, _ = run(capsys, "--help")
    epilog = " ".join(out.split()).split("Exit codes:")[1]
    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text(encoding="utf-8")
    for value in codes:
        assert f" {value} " in f" {epilog}", f"bcaco --help does not list exit code {value}"
        assert f"| {value} |" in readme, f"the README's exit-code table does not list {value}"


def test_planners_lists_every_planner_and_parameter(capsys, test_planners):
    code, out, _ = run(capsys, "planners")
    assert code == 0
    for name, cls in PLANNERS.items():
        assert name in out
        assert cls.moves in out
        for spec in cls.Params.specs():
            assert spec.name in out and spec.range in out
    assert "stochastic" in out and "deterministic" in out


def test_planners_json(capsys, test_planners):
    code, out, _ = run(capsys, "planners --json")
    assert code == 0
    info = {p["name"]: p for p in json.loads(out)}
    assert set(info) == set(PLANNERS)
    fail = info["test-fail"]
    assert fail["stochastic"] is True and fail["summary"]
    params = [(p["name"], p["default"], p["type"]) for p in fail["params"]]
    assert params == [("iterations", 3, "int"), ("ants", 2, "int")]
    assert fail["params"][0]["range"] == "[1, inf)" and fail["params"][0]["help"]


# -- demo ------------------------------------------------------------------------------------------------


@needs("astar")
def test_demo_code_path_with_astar(tmp_path):
    from bcaco.cli.demo import run_demo

    buf = io.StringIO()
    summary = run_demo(tmp_path / "demo", seed=0, planner="astar", stream=buf)
    text = buf.getvalue()
    assert summary["ok"]
    for fragment in ("34.0285", "34.3848", "30.9300", "35.2132", "TDI-MSACO", "IACO", "looser"):
        assert fragment in text, fragment
    assert summary["plot"].read_bytes()[:4] == b"\x89PNG"
    assert json.loads(summary["json"].read_text())["planner"] == "astar"


@needs("bc-aco")
def test_demo_command(capsys, tmp_path):
    out_dir = tmp_path / "out" / "demo"
    code, out, err = run(capsys, "demo --seed 0 --out", out_dir)
    assert code == 0, err
    png, js = out_dir / "bcaco_g20_classic.png", out_dir / "bcaco_g20_classic.json"
    assert png.stat().st_size > 1024 and str(png) in out and str(js) in out
    data = json.loads(js.read_text())
    assert data["planner"] == "bc-aco" and data["seed"] == 0 and data["collision"] == "touch"
    assert "BC-ACO" in out and "ratio" in out


# -- the entry point, out of process ---------------------------------------------------------------------


def _env():
    env = dict(os.environ)
    env.pop("BCACO_DEBUG", None)
    return env


@needs("astar")
def test_python_dash_m_bcaco_plan(tmp_path):
    argv = [
        sys.executable,
        "-m",
        "bcaco",
        *shlex.split(f"plan {MAP20} --planner astar --collision touch --json -"),
    ]
    proc = subprocess.run(argv, capture_output=True, text=True, timeout=120, env=_env(), cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert data["status"] == "ok" and data["length"] == pytest.approx(34.3848, abs=1e-4)


def test_cli_import_does_not_load_matplotlib():
    code = "import sys, bcaco.cli; print('matplotlib' in sys.modules)"
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, env=_env()
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "False"
