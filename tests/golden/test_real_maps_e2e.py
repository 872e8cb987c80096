"""End to end on every real map of ``shared/data/ros_maps``: file → filled, inflated planning grid → path
→ world trajectory.

For each map a start and goal are picked deterministically in the largest free region of the inflated
planning grid (two far-apart cells); "theta-star" and "bc-aco" (fewer ants and iterations here; the bundled
tb3_sandbox also with the defaults) must return paths that are collision-free in the inflated grid (checked
by bcaco and by the independent reference test of ``tests/helpers.py``), whose cell centres keep the robot
radius from every obstacle, and whose world points — the path's centres, points along its segments and the
LQ-S smoothed trajectory — lie on free pixels of the original image.
"""

from __future__ import annotations

import numpy as np
import pytest

import bcaco
from bcaco.maps.convert import clearance, far_apart_pair, largest_component_cells
from bcaco.maps.pipeline import prepare
from bcaco.results import result_to_dict
from tests.helpers import reference_segment_free, shared_data

#: (file, cell size m, robot radius m, image resolution m/px or None). Coarse enough to stay fast.
CASES = [
    ("tb3_sandbox.yaml", 0.1, 0.1, None),
    ("depot.yaml", 0.25, 0.2, None),
    ("warehouse.yaml", 0.3, 0.15, None),
    ("willow-2010-02-18-0.10.yaml", 0.3, 0.25, None),
    ("hospital_section.png", 0.185, 0.1, 0.037),
]
FAST_ACO = {"iterations": 10, "ants": 10}


def free_pixel_lookup(scene):
    """A function world (x, y) -> True when the fine pixel under it is free in the original image."""
    fine = scene.fine
    free = scene.ros.free if scene.ros is not None else ~fine.occupancy

    def is_free(xy) -> bool:
        r, c = fine.world_to_cell((float(xy[0]), float(xy[1])))
        return bool(fine.in_bounds((r, c)) and free[r, c])

    return is_free


def check_result(scene, res, label: str) -> None:
    grid = scene.grid
    assert res.status is bcaco.Status.OK, (label, res.message)
    path = res.path
    # collision-free in the inflated grid, by bcaco's exact test and by the independent reference
    assert bcaco.path_is_free(grid.occupancy, path, "strict"), label
    for a, b in zip(path, path[1:], strict=False):
        assert reference_segment_free(grid.occupancy, a, b, "strict"), (label, a, b)
    # the robot radius is kept at every vertex (distance from its centre to the filled grid's obstacles)
    for cell in path:
        assert clearance(scene.filled, cell) > scene.robot_radius, (label, cell)
    # world points lie in free space of the original image
    is_free = free_pixel_lookup(scene)
    world = np.asarray(result_to_dict(res, grid)["path_world"], dtype=float)
    assert world.shape == (len(path), 2)
    assert all(is_free(p) for p in world), label
    for p, q in zip(world, world[1:], strict=False):
        n = max(2, int(np.hypot(*(q - p)) / (0.25 * scene.fine.resolution)))
        for t in np.linspace(0.0, 1.0, n):
            assert is_free(p + t * (q - p)), (label, p, q, t)
    traj = bcaco.smooth(res, grid, "lqs")
    assert traj.collision_free, label
    assert all(is_free(p) for p in grid.points_to_world(np.asarray(traj.points))), label


@pytest.mark.parametrize("name, cell_size, radius, resolution", CASES, ids=[c[0] for c in CASES])
def test_real_map_end_to_end(name, cell_size, radius, resolution):
    scene = prepare(
        shared_data("ros_maps", name), cell_size=cell_size, robot_radius=radius, resolution=resolution
    )
    grid = scene.grid
    assert grid.resolution == pytest.approx(cell_size)
    assert grid.origin == scene.fine.origin
    assert grid.obstacle_count > scene.filled.obstacle_count  # the radius blocks cells at this cell size
    comp = largest_component_cells(grid)
    assert len(comp) > 100
    start, goal = far_apart_pair(comp)
    results = {}
    for planner, params in (("theta-star", {}), ("bc-aco", FAST_ACO)):
        res = bcaco.plan(grid, start, goal, planner=planner, seed=0, **params)
        check_result(scene, res, f"{name} {planner}")
        results[planner] = res
    # a sanity bound: BC-ACO's any-angle path is not absurdly longer than Theta*'s
    assert results["bc-aco"].length <= 2.0 * results["theta-star"].length


def test_bundled_tb3_sandbox_with_default_bc_aco():
    scene = prepare("ros:tb3_sandbox", cell_size=0.1, robot_radius=0.1)
    start, goal = far_apart_pair(largest_component_cells(scene.grid))
    res = bcaco.plan(scene.grid, start, goal, planner="bc-aco", seed=0)  # Table I defaults: K = M = 50
    check_result(scene, res, "tb3_sandbox bc-aco defaults")
    ref = bcaco.plan(scene.grid, start, goal, planner="theta-star")
    assert res.length <= 1.1 * ref.length
    assert res.length_m == pytest.approx(res.length * 0.1)
