"""Issue 15 item 9: after ``import bcaco`` the subpackages the README names are reachable as attributes
(imported on first use, PEP 562), and ``import bcaco`` still does not import them."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

import bcaco

NAMES = [
    "maps.pipeline.prepare",
    "maps.world.poses_from_points",
    "maps.synthetic.random_map",
    "maps.synthetic.u_trap",
    "maps.bags.write_path_bag",
    "maps.bags.read_path_bag",
    "maps.occupancy",
    "maps.ros_messages",
    "viz.scene_plot.plot_scene",
    "bench.store.Store",
    "ros.grid_from_msg",
    "smoothing.smooth",
]

PROBE = """
import json, sys
import bcaco
before = sorted(m for m in sys.modules if m.startswith(("bcaco.viz", "bcaco.bench", "bcaco.ros",
                                                        "bcaco.maps.pipeline", "bcaco.maps.bags")))
found = {}
for name in NAMES:
    obj = bcaco
    for part in name.split("."):
        obj = getattr(obj, part)
    found[name] = getattr(obj, "__name__", type(obj).__name__)
print(json.dumps({"before": before, "found": found}))
"""


def test_readme_subpackages_are_attributes_of_a_fresh_import():
    code = f"NAMES = {NAMES!r}\n{PROBE}"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    info = json.loads(out.stdout)
    assert info["before"] == [], "import bcaco imported them eagerly"
    assert info["found"]["maps.pipeline.prepare"] == "prepare"
    assert info["found"]["viz.scene_plot.plot_scene"] == "plot_scene"
    assert info["found"]["maps.occupancy"] == "bcaco.maps.occupancy"
    assert set(info["found"]) == set(NAMES)


@pytest.mark.parametrize("module, name", [(bcaco, "nosuchthing"), (bcaco.maps, "nosuchmodule")])
def test_other_names_still_raise_attribute_error(module, name):
    with pytest.raises(AttributeError, match=name):
        getattr(module, name)


def test_dir_lists_the_lazy_names():
    assert {"viz", "bench", "smooth"} <= set(dir(bcaco))
    assert {"pipeline", "world", "synthetic", "bags"} <= set(dir(bcaco.maps))


def test_kernel_module_waits_for_another_threads_import(tmp_path, monkeypatch):
    """The ROS 2 node imports kernel modules in a warm-up thread while a request may already plan: a
    module still being imported by another thread (in ``sys.modules`` from the start) is returned only once
    its import has finished, never partly initialised."""
    import threading
    import types

    from bcaco.planners.base import kernel_module

    gate = types.ModuleType("bcaco_test_gate")
    gate.started, gate.release = threading.Event(), threading.Event()
    monkeypatch.setitem(sys.modules, "bcaco_test_gate", gate)
    (tmp_path / "bcaco_test_slow.py").write_text(
        "import bcaco_test_gate as gate\ngate.started.set()\ngate.release.wait(10)\nREADY = True\n"
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.delitem(sys.modules, "bcaco_test_slow", raising=False)
    importer = threading.Thread(target=__import__, args=("bcaco_test_slow",))
    importer.start()
    try:
        assert gate.started.wait(10)
        assert "bcaco_test_slow" in sys.modules  # mid-import: the case the fast path must not take
        threading.Timer(0.2, gate.release.set).start()
        module = kernel_module("bcaco_test_slow")
        assert module.READY is True
    finally:
        gate.release.set()
        importer.join(10)
        sys.modules.pop("bcaco_test_slow", None)
