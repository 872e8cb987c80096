"""Every command of the README and the docs pages runs as written, and every output they show is what the
command prints today (:mod:`tests.docs_outputs` reads the blocks and regenerates the outputs).

The commands run in one scratch folder with what a fresh clone has (``src`` for the bundled files the
examples name by path; ``../shared/data`` only when the optional data folder is beside the checkout), in
page order (README first), each command once. What differs from the text, all listed here:

* :data:`SKIP`: lines that need what a test machine does not have (ROS 2 and a running graph, a Dask
  scheduler on the network), each with its reason; lines reading the MovingAI data skip, saying where it
  comes from, when ``../shared/data`` is absent;
* ``recording/`` (docs/ros.md) is a rosbag2 folder as ``ros2 bag record /map`` writes it: written here
  with the bundled tb3_sandbox when ``rosbags`` is installed;
* benchmark lines run with ``--runs 1`` (:data:`RUNS`): the pages' counts (50, 20, 3) are for real
  measurements and take minutes to hours; the command line is otherwise the page's. They are marked
  ``slow`` (``-m "not slow"`` leaves them out);
* timings in shown outputs are compared as ``<t>`` (:func:`tests.docs_outputs.normalise`).
"""

from __future__ import annotations

import doctest
import json
import shlex
from functools import cache

import pytest

from tests.docs_outputs import (
    PAGES,
    README,
    TimingChecker,
    console_commands,
    make_workspace,
    normalise,
    pycon_tests,
    run_command,
    sh_commands,
)
from tests.helpers import PROJECT_ROOT, SHARED_DATA

#: A line containing this text is not run, for this reason.
SKIP = {
    "bcaco ros-node": "needs ROS 2 (rclpy, the 'ros' extra) and a running ROS graph to talk to",
    "bcaco map-publisher": "publishes until Ctrl-C (tests/ros/test_map_publisher.py runs it on ROS 2)",
    "--scheduler tcp://": "needs a Dask scheduler on the network (tcp://scheduler-host:8786)",
}
NO_DATA = (
    f"needs the MovingAI benchmark files in {SHARED_DATA / 'movingai'} (not in the repository: MovingAI's "
    "benchmarks, movingai.com/benchmarks; docs/benchmarks.md says where they go)"
)
#: Benchmark runs per pair used here instead of the pages' (see the module docstring).
RUNS = "1"

TEXTS = {page: page.read_text(encoding="utf-8") for page in PAGES}
COMMANDS = list(dict.fromkeys(c for page in PAGES for c in sh_commands(TEXTS[page])))
SHOWN = [s for page in PAGES for s in console_commands(page, TEXTS[page])]
README_COMMANDS = sh_commands(TEXTS[README])


def test_the_pages_have_the_commands_we_expect():
    assert len(README_COMMANDS) >= 10 and len(COMMANDS) >= 25
    assert any(c.startswith("bcaco plan literature:g20_classic") for c in README_COMMANDS)
    assert "bcaco report results.sqlite --out report/" in COMMANDS
    assert any(s.page == README for s in SHOWN) and len(SHOWN) >= 4


def test_the_readme_is_a_front_page():
    text = TEXTS[README]
    demo, test = text.splitlines()[3:5]  # the first two commands: set-up
    assert demo.startswith("make demo    # creates .venv") and test.startswith("make test    # creates .venv")
    assert ". .venv/bin/activate" in text and ".venv/bin/bcaco" in text
    assert len(text.splitlines()) <= 300
    for name in ("my_map.txt", "room.map", "floor.png", "my_maps/"):
        assert name not in text, f"{name}: a file a fresh clone does not have"


def as_run(command: str) -> str:
    """The command run for a page's command (``--runs`` lowered for benches, see :data:`RUNS`)."""
    argv = shlex.split(command)
    if argv[1] == "bench":
        if "--runs" in argv:
            argv[argv.index("--runs") + 1] = RUNS
        else:
            argv += ["--runs", RUNS]
    return shlex.join(argv)


def _write_bag(path) -> bool:
    """``recording/``: a rosbag2 (MCAP) with the bundled tb3_sandbox on ``/map``; False without rosbags."""
    try:
        from rosbags.rosbag2 import StoragePlugin, Writer
        from rosbags.typesys import Stores, get_typestore
    except ImportError:
        return False
    from bcaco.maps.map_server import read_ros_occupancy, ros_map_path
    from bcaco.maps.ros_messages import msg_from_grid, rosbags_kit

    store = get_typestore(Stores.ROS2_KILTED)
    ros = read_ros_occupancy(ros_map_path("tb3_sandbox"))
    msg = msg_from_grid(ros.to_grid(), (1, 0), "map", rosbags_kit(store), unknown=ros.unknown)
    kind = "nav_msgs/msg/OccupancyGrid"
    with Writer(path, version=Writer.VERSION_LATEST, storage_plugin=StoragePlugin.MCAP) as w:
        conn = w.add_connection("/map", kind, typestore=store)
        w.write(conn, 10**9, store.serialize_cdr(msg, kind))
    return True


@pytest.fixture(scope="module")
def workspace(tmp_path_factory):
    work = make_workspace(tmp_path_factory.mktemp("pages"))
    return {"work": work, "bag": _write_bag(work / "recording")}


@cache
def _outcomes() -> dict[str, tuple[int, str, str]]:
    return {}


def _needs_data(command: str) -> bool:
    return "movingai" in command or "../shared/data" in command


def run_pages(workspace, upto: str) -> tuple[int, str, str]:
    """Run the pages' commands in order up to ``upto`` (each once); the outcome of ``upto``."""
    done = _outcomes()
    for c in COMMANDS[: COMMANDS.index(upto) + 1] if upto in COMMANDS else [upto]:
        skipped = any(key in c for key in SKIP) or (_needs_data(c) and not SHARED_DATA.is_dir())
        skipped = skipped or (c.startswith("bcaco plan recording/") and not workspace["bag"])
        if c not in done and not skipped:
            done[c] = run_command(as_run(c), workspace["work"])
    return done[upto]


def _params():
    out = []
    for k, c in enumerate(COMMANDS):
        marks = []
        why = next((why for key, why in SKIP.items() if key in c), None)
        if why:
            marks.append(pytest.mark.skip(reason=why))
        if c.startswith(("bcaco bench", "bcaco demo", "bcaco report", "bcaco smooth-figure")):
            marks.append(pytest.mark.slow)
        out.append(pytest.param(c, marks=marks, id=f"{k:02d} {c[:70]}"))
    return out


@pytest.mark.parametrize("command", _params())
def test_a_page_command_runs_as_written(workspace, command):
    if _needs_data(command) and not SHARED_DATA.is_dir():
        pytest.skip(NO_DATA)
    if command.startswith("bcaco plan recording/") and not workspace["bag"]:
        pytest.skip("rosbags (the 'bags' extra) is not installed: no bag to read")
    code, out, err = run_pages(workspace, command)
    assert code == 0, f"{command}\nexit {code}\nstdout: {out[-2000:]}\nstderr: {err[-2000:]}"
    assert "error:" not in err and "Traceback" not in err
    if command.endswith("--json -"):
        assert json.loads(out)["status"] == "ok"


@pytest.mark.parametrize("shown", SHOWN, ids=[f"{s.page.name}: {s.command[:60]}" for s in SHOWN])
def test_a_shown_output_is_what_the_command_prints(workspace, shown):
    if _needs_data(shown.command) and not SHARED_DATA.is_dir():
        pytest.skip(NO_DATA)
    code, out, err = run_command(shown.command, workspace["work"])
    assert code == 0 or "error:" in shown.output
    assert normalise(out + err) == normalise(shown.output), (
        f"{shown.page.relative_to(PROJECT_ROOT)}: the output shown for\n  {shown.command}\nis not what it "
        "prints; regenerate with: .venv/bin/python -m tests.docs_outputs --write"
    )


@pytest.mark.parametrize("page", [p for p in PAGES if "```pycon" in TEXTS[p]], ids=lambda p: p.name)
def test_a_pages_python_session_prints_what_it_shows(page):
    runner = doctest.DocTestRunner(checker=TimingChecker(), optionflags=doctest.NORMALIZE_WHITESPACE)
    for test in pycon_tests(page, TEXTS[page]):
        runner.run(test)
    assert runner.failures == 0, "regenerate with: .venv/bin/python -m tests.docs_outputs --write"
