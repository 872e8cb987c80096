"""``bcaco validate MAP RESULT.json|POINTS.csv``: valid paths (exit 0, ``valid, length L``), the first
violation (exit 4), bad input (exit 2, one ``error:`` line). In-process via :func:`tests.helpers.run_cli`."""

from __future__ import annotations

import json
import math

import pytest

from tests.helpers import assert_input_error
from tests.helpers import run_cli as run

#: 4 x 4; the lattice point (2, 2) lies between blocked (1, 2) north-east and (2, 1) south-west.
DOUBLE = "0 0 0 0\n0 0 1 0\n0 1 0 0\n0 0 0 0\n"


@pytest.fixture
def grid_file(tmp_path):
    path = tmp_path / "double.txt"
    path.write_text(DOUBLE)
    return path


def corner_json(tmp_path, points, collision="gppc", name="result.json"):
    """A corner-mode result as ``bcaco plan --json`` writes it (the keys validate reads, and a few more)."""
    path = tmp_path / name
    doc = {"planner": "exact", "status": "ok", "collision": collision, "vertices": "corners"}
    doc.update(points=[list(p) for p in points], length=None, path=[])
    path.write_text(json.dumps(doc))
    return path


def test_a_valid_corner_json(capsys, tmp_path, grid_file):
    result = corner_json(tmp_path, [(0, 0), (3, 1), (4, 4)])  # leaves (3, 1) beside the blocked (1, 2)
    code, out, err = run(capsys, "validate", grid_file, result)
    assert (code, err) == (0, "")
    assert out == f"valid, length {2 * math.sqrt(10):.4f}\n" == "valid, length 6.3246\n"


def test_an_invalid_corner_json_names_the_first_violation(capsys, tmp_path, grid_file):
    result = corner_json(tmp_path, [(0.5, 0.5), (0.5, 1.5), (3.5, 3.5)])
    code, out, err = run(capsys, "validate", grid_file, result)
    assert (code, err) == (4, "")
    assert out == "invalid: segment 1 (0.5, 1.5) -> (3.5, 3.5) enters blocked cell (row 2, col 1)\n"


def test_the_jsons_rule_unless_collision_is_given(capsys, tmp_path, grid_file):
    through = [(0.5, 0.5), (3.5, 3.5)]  # through the double corner (2, 2)
    code, out, _ = run(capsys, "validate", grid_file, corner_json(tmp_path, through, "touch"))
    assert (code, out) == (0, f"valid, length {3 * math.sqrt(2):.4f}\n")
    code, out, _ = run(
        capsys, "validate", grid_file, corner_json(tmp_path, through, "touch"), "--collision gppc"
    )
    assert code == 4
    assert out == "invalid: segment 0 (0.5, 0.5) -> (3.5, 3.5) passes through the double corner at (2, 2)\n"
    code, out, _ = run(capsys, "validate", grid_file, corner_json(tmp_path, through, "gppc"))
    assert code == 4


def test_a_centre_mode_json_of_bcaco_plan_validates_with_its_length(capsys, tmp_path):
    result = tmp_path / "plan.json"
    argv = "plan literature:g20_classic --start 0,0 --goal 19,19 --planner astar --collision strict --json"
    code, _, err = run(capsys, argv, result)
    assert code == 0, err
    doc = json.loads(result.read_text())
    code, out, err = run(capsys, "validate literature:g20_classic", result)
    assert (code, err) == (0, "")
    assert out == f"valid, length {doc['length']:.4f}\n"
    code, out, _ = run(capsys, "validate literature:g20_classic", result, "--collision touch")
    assert (code, out) == (0, f"valid, length {doc['length']:.4f}\n")


def test_a_csv_of_points(capsys, tmp_path, grid_file):
    csv = tmp_path / "theirs.csv"
    csv.write_text("# from another planner\nx,y\n0,0\n\n3,1\n  4 , 4\n")
    code, out, err = run(capsys, "validate", grid_file, csv)
    assert (code, out, err) == (0, "valid, length 6.3246\n", "")
    csv.write_text("0.5,0.5\n3.5,3.5\n")  # no header; the default rule is gppc
    code, out, _ = run(capsys, "validate", grid_file, csv)
    assert (code, out) == (
        4,
        "invalid: segment 0 (0.5, 0.5) -> (3.5, 3.5) passes through the double corner at (2, 2)\n",
    )


def test_a_movingai_map_where_trees_block(capsys, tmp_path):
    """The GPPC convention: in a MovingAI map only '.', 'G' and 'S' are passable."""
    grid = tmp_path / "tiny.map"
    grid.write_text("type octile\nheight 2\nwidth 2\nmap\n.T\nT.\n")
    csv = tmp_path / "p.csv"
    csv.write_text("0.5,0.5\n1.5,1.5\n")
    code, out, _ = run(capsys, "validate", grid, csv)
    assert (code, out) == (
        4,
        "invalid: segment 0 (0.5, 0.5) -> (1.5, 1.5) passes through the double corner at (1, 1)\n",
    )
    code, out, _ = run(capsys, "validate", grid, csv, "--collision touch")
    assert (code, out) == (0, f"valid, length {math.sqrt(2):.4f}\n")


@pytest.mark.parametrize(
    "text, line, fragment",
    [
        ("x,y\n0,0\n1,zz\n", 3, "'1,zz'"),
        ("0,0\n1,1,1\n", 2, "'1,1,1'"),
        ("0,0\nx,y\n", 2, "'x,y'"),  # a header only before the first row
        ("# c\n0,nan\n", 2, "'0,nan'"),
    ],
)
def test_a_bad_csv_row_is_one_error_line_naming_file_and_line(
    capsys, tmp_path, grid_file, text, line, fragment
):
    csv = tmp_path / "bad.csv"
    csv.write_text(text)
    code, out, err = run(capsys, "validate", grid_file, csv)
    assert_input_error(code, err, f"{csv}:{line}:", fragment)
    assert out == ""


def test_strict_wants_cell_centres(capsys, tmp_path, grid_file):
    result = corner_json(tmp_path, [(0.5, 0.5), (1, 0.5), (3.5, 0.5)])
    code, out, err = run(capsys, "validate", grid_file, result, "--collision strict")
    assert_input_error(code, err, "point 1 (1, 0.5) is no cell centre")
    assert out == ""
    centres = corner_json(tmp_path, [(0.5, 0.5), (1.5, 1.5), (2.5, 2.5)], name="centres.json")
    code, out, _ = run(capsys, "validate", grid_file, centres, "--collision strict")
    assert code == 4
    assert out == (
        "invalid: segment 1 (1.5, 1.5) -> (2.5, 2.5) touches blocked cell (row 1, col 2) at its corner "
        "(2, 2) (strict)\n"
    )
    code, out, _ = run(capsys, "validate", grid_file, centres, "--collision touch")
    assert (code, out) == (0, f"valid, length {2 * math.sqrt(2):.4f}\n")


def test_bad_inputs(capsys, tmp_path, grid_file):
    code, _, err = run(capsys, "validate", grid_file, tmp_path / "nope.json")
    assert_input_error(code, err, "no such file")
    empty = tmp_path / "no_path.json"
    empty.write_text(json.dumps({"status": "no_path", "collision": "gppc", "points": []}))
    code, _, err = run(capsys, "validate", grid_file, empty)
    assert_input_error(code, err, "no path to validate", "no_path")
    broken = tmp_path / "broken.json"
    broken.write_text('{"points": [[0, 0], [1]]}')
    code, _, err = run(capsys, "validate", grid_file, broken)
    assert_input_error(code, err, "point 1 must be a pair")
    code, _, err = run(capsys, "validate", tmp_path / "nomap.txt", corner_json(tmp_path, [(0, 0), (1, 1)]))
    assert code == 2 and err.startswith("error: ")


def test_help_lists_validate_and_exit_code_4(capsys):
    code, out, _ = run(capsys, "--help")
    assert code == 0 and "validate" in out and "4 validate found the path invalid" in " ".join(out.split())
    code, out, _ = run(capsys, "validate --help")
    assert code == 0 and "4 invalid" in out
