"""Issue 15: the API takes an occupancy array as a map, refuses everything else and a negative memory
limit with one InputError line; a planner without parameters says so."""

from __future__ import annotations

import numpy as np
import pytest

import bcaco
from bcaco.errors import InputError


@pytest.mark.parametrize("dtype", [bool, np.int8, np.uint8, np.int64])
def test_a_numpy_array_is_a_map(dtype):
    occ = np.zeros((5, 5), dtype=dtype)
    occ[1:4, 2] = 1
    res = bcaco.plan(occ, (0, 0), (4, 4), planner="astar")
    grid = bcaco.GridMap(occ.astype(bool))
    assert res and res.length == bcaco.plan(grid, (0, 0), (4, 4), planner="astar").length


@pytest.mark.parametrize(
    ("bad", "needle"),
    [
        (np.zeros((5, 5), dtype=float), "must be 2-D of bool or integer dtype"),
        (np.zeros((2, 2, 2), dtype=bool), "got a 3-D bool array"),
        ([[0, 0], [0, 0]], "map must be a GridMap, a path or a 2-D occupancy array, got list"),
        (42, "got int"),
    ],
)
def test_other_maps_are_one_clear_input_error(bad, needle):
    with pytest.raises(InputError, match=needle) as err:
        bcaco.plan(bad, (0, 0), (1, 1))
    assert "\n" not in str(err.value)


@pytest.mark.parametrize("limit", [-1, 1.5, True])
def test_memory_limit_must_be_a_non_negative_byte_count(limit):
    with pytest.raises(InputError, match="memory_limit must be a non-negative number of bytes"):
        bcaco.plan(np.zeros((3, 3), dtype=bool), (0, 0), (2, 2), memory_limit=limit)


def test_a_planner_without_parameters_says_so():
    with pytest.raises(InputError) as err:
        bcaco.plan(np.zeros((3, 3), dtype=bool), (0, 0), (2, 2), planner="exact", ants=3)
    assert str(err.value) == "exact: unknown parameter 'ants'; exact takes no parameters"


def test_an_unknown_parameter_lists_the_valid_ones():
    with pytest.raises(InputError) as err:
        bcaco.plan(np.zeros((3, 3), dtype=bool), (0, 0), (2, 2), planner="astar", ants=3)
    assert str(err.value) == "astar: unknown parameter 'ants'; valid parameters: landmarks"


def test_bcaco_movingai_pointing_nowhere_is_refused(monkeypatch, capsys):
    from tests.helpers import assert_input_error, run_cli

    monkeypatch.setenv("BCACO_MOVINGAI", "/nowhere")
    code, _, err = run_cli(capsys, "bench", "movingai", "--runs", "1", "--db", "/tmp/never-written.sqlite")
    assert_input_error(code, err, "BCACO_MOVINGAI=/nowhere")


def test_a_garbage_npy_is_refused_without_suggesting_pickles(tmp_path):
    p = tmp_path / "g.npy"
    p.write_bytes(b"garbage" * 10)
    with pytest.raises(InputError) as err:
        bcaco.load_map(p)
    assert "not a NumPy .npy array" in str(err.value) and "pickle" not in str(err.value)


def test_a_missing_scen_is_a_missing_scenario_file(tmp_path):
    with pytest.raises(InputError, match="scenario file not found: "):
        bcaco.maps.read_scen(tmp_path / "x.scen")
