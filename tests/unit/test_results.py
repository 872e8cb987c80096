"""JSON form of a PlanResult: exactly SPEC §5's keys, strict JSON (inf → null), lossless round trip."""

from __future__ import annotations

import json
import math
import types

import numpy as np
import pytest

import bcaco
from bcaco.errors import InputError
from bcaco.planners.base import PLANNERS
from bcaco.planners.result import PlanResult, Status
from bcaco.results import (
    EXTRA_KEYS,
    SCHEMA_KEYS,
    dumps,
    read_json,
    result_from_dict,
    result_to_dict,
    write_json,
)

SPEC_KEYS = [
    "planner",
    "status",
    "collision",
    "vertices",
    "start",
    "goal",
    "start_point",
    "goal_point",
    "path",
    "points",
    "length",
    "length_m",
    "cost",
    "nodes",
    "iterations",
    "stable_iteration",
    "history",
    "time_s",
    "time_to_stable_s",
    "seed",
    "params",
    "smoothed",
]


def make(**changes) -> PlanResult:
    base = dict(
        status=Status.OK,
        path=((0, 0), (1, 1), (1, 3)),
        length=math.sqrt(2) + 2,
        nodes=3,
        iterations=4,
        stable_iteration=3,
        history=(math.inf, 5.0, math.sqrt(2) + 2, math.sqrt(2) + 2),
        time_s=0.25,
        time_to_stable_s=0.125,
        seed=11,
        params={"iterations": 4, "boost": "estimate", "patience": None},
        planner="bc-aco",
        collision="touch",
        start=(0, 0),
        goal=(1, 3),
        length_m=None,
        message="",
        stats={"lost_ants": 2},
    )
    base.update(changes)
    return PlanResult(**base)


def test_schema_keys_are_the_spec_keys():
    assert list(SCHEMA_KEYS) == SPEC_KEYS
    assert set(EXTRA_KEYS) == {"cost_weight", "message", "stats", "path_world"}


def test_result_to_dict_schema_and_types():
    d = result_to_dict(make())
    assert list(d) == SPEC_KEYS + list(EXTRA_KEYS)
    assert d["status"] == "ok" and type(d["status"]) is str
    assert d["start"] == [0, 0] and d["goal"] == [1, 3]
    assert d["path"] == [[0, 0], [1, 1], [1, 3]]
    assert d["length"] == pytest.approx(math.sqrt(2) + 2)
    assert d["history"][0] is None and d["history"][1] == 5.0  # inf -> null
    assert d["seed"] == 11 and d["smoothed"] is None and d["length_m"] is None
    assert d["params"] == {"iterations": 4, "boost": "estimate", "patience": None}
    assert d["stats"] == {"lost_ants": 2}
    json.dumps(d, allow_nan=False)  # strict JSON


def test_no_path_length_is_null():
    r = make(status=Status.NO_PATH, path=(), length=math.inf, nodes=0, history=(), stable_iteration=0)
    d = result_to_dict(r)
    assert d["status"] == "no_path" and d["length"] is None and d["path"] == []
    assert "Infinity" not in dumps(d) and "NaN" not in dumps(d)


def test_numpy_values_and_nan_are_plain_json():
    r = make(
        params={"alpha": np.float64(3.0), "ants": np.int32(5), "flag": np.bool_(True)},
        stats={"arr": np.array([1, 2]), "bad": float("nan")},
        time_s=np.float64(0.5),
    )
    d = json.loads(dumps(result_to_dict(r)))
    assert d["params"] == {"alpha": 3.0, "ants": 5, "flag": True}
    assert d["stats"] == {"arr": [1, 2], "bad": None}
    assert d["time_s"] == 0.5


def test_length_m_from_the_map_resolution():
    grid = bcaco.GridMap(np.zeros((2, 4)), resolution=0.1)
    d = result_to_dict(make(), grid)
    assert d["length_m"] == pytest.approx((math.sqrt(2) + 2) * 0.1)
    assert result_to_dict(make(length_m=7.0), grid)["length_m"] == 7.0  # the result's own value wins


def test_smoothed_from_mapping_or_object():
    pts = np.array([[0.5, 0.5], [1.0, 1.2], [3.5, 1.5]])
    obj = types.SimpleNamespace(
        method="lqs",
        points=pts,
        length=3.3,
        max_curvature=np.float64(2.0),
        max_deviation=0.2,
        collision_free=np.bool_(True),
    )
    d = result_to_dict(make(), smoothed=obj)["smoothed"]
    assert d == {
        "method": "lqs",
        "points": pts.tolist(),
        "length": 3.3,
        "max_curvature": 2.0,
        "max_deviation": 0.2,
        "collision_free": True,
    }
    assert result_to_dict(make(), smoothed=dict(d))["smoothed"] == d
    json.dumps(d, allow_nan=False)


@pytest.mark.parametrize(
    "result",
    [
        make(),
        make(
            status=Status.NO_PATH,
            path=(),
            length=math.inf,
            nodes=0,
            history=(),
            stable_iteration=0,
            seed=None,
            message="no path: different components",
            stats={},
        ),
        make(status=Status.FAILED, path=(), length=math.inf, nodes=0, history=(math.inf,) * 3, length_m=None),
        make(length_m=1.25, params={}),
    ],
)
def test_round_trip(result):
    text = dumps(result_to_dict(result))
    back = result_from_dict(json.loads(text))
    assert back == result
    assert back.status is result.status


@pytest.mark.skipif("astar" not in PLANNERS, reason="astar not registered")
def test_round_trip_of_a_real_result(tmp_path):
    grid = bcaco.maps.literature("g20_classic")
    r = bcaco.plan(grid, (0, 0), (19, 19), planner="astar", collision="touch")
    path = tmp_path / "r.json"
    write_json(path, result_to_dict(r, grid))
    assert read_json(path) == r


def test_write_json_to_stdout(capsys):
    write_json("-", result_to_dict(make()))
    out = capsys.readouterr().out
    assert json.loads(out)["planner"] == "bc-aco"
    assert out.endswith("}\n")
    assert '"path": [[0, 0], [1, 1], [1, 3]]' in out  # one line per key, compact values


def test_write_json_unwritable_names_the_file(tmp_path):
    target = tmp_path / "no_dir" / "r.json"
    with pytest.raises(InputError, match="no_dir"):
        write_json(target, {"a": 1})


def test_result_from_dict_rejects_incomplete_and_bad_status():
    d = result_to_dict(make())
    with pytest.raises(InputError, match="missing keys: path"):
        result_from_dict({k: v for k, v in d.items() if k != "path"})
    with pytest.raises(InputError, match="unknown status"):
        result_from_dict({**d, "status": "great"})


def test_read_json_bad_file(tmp_path):
    p = tmp_path / "bad.json"
    p.write_text("{not json")
    with pytest.raises(InputError, match=r"bad\.json, line 1"):
        read_json(p)
