"""Files a command cannot write or should not read are refused before any work, in one line: unwritable
outputs, special files as inputs, wrong types in the API; a time-limited run without a path says so; an
image too large for Pillow meets our memory limit first; library errors name parameters, the CLI flags."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np
import pytest

import bcaco
from bcaco.cli.common import EXIT_STOPPED, error_line
from bcaco.errors import InputError, MemoryLimitError
from bcaco.files import check_input_file, check_output_file, check_output_folder
from tests.helpers import assert_input_error, run_cli

G20 = "literature:g20_classic --start 0,0 --goal 19,19"


def _unwritable_folder(tmp_path: Path) -> Path:
    """A folder no file can be created in: read-only for an ordinary user; for root (who ignores the
    mode bits) Linux's /sys, which refuses new files to everyone."""
    if os.geteuid() != 0:
        d = tmp_path / "ro"
        d.mkdir()
        d.chmod(0o500)
        return d
    if not (sys.platform.startswith("linux") and Path("/sys").is_dir()):
        pytest.skip("needs a folder root cannot write in (Linux's /sys)")
    return Path("/sys")


@pytest.fixture
def fifo(tmp_path):
    if not hasattr(os, "mkfifo"):
        pytest.skip("no FIFOs on this platform")
    p = tmp_path / "map.txt"
    os.mkfifo(p)
    return p


@pytest.mark.parametrize(
    "flag, what",
    [
        ("--json {}/r.json", "JSON file"),
        ("--plot {}/r.png", "plot file"),
        ("--animate {}/r.gif", "animation file"),
        ("--trajectory {}/t.csv", "trajectory file"),
    ],
)
def test_an_unwritable_output_is_refused_before_the_run(capsys, tmp_path, flag, what):
    folder = _unwritable_folder(tmp_path)
    code, out, err = run_cli(capsys, "plan", G20, flag.format(folder))
    assert_input_error(code, err, what, str(folder), "cannot be written")
    assert out == ""  # no summary: nothing was planned


def test_bench_and_report_probe_their_outputs(capsys, tmp_path):
    folder = _unwritable_folder(tmp_path)
    code, _, err = run_cli(
        capsys, "bench", "literature:g20_classic", "--planners astar", "--db", folder / "x.db"
    )
    assert_input_error(code, err, f"results database {folder}/x.db", "cannot create or write it there")
    db = tmp_path / "r.sqlite"
    code, _, err = run_cli(capsys, "bench", "literature:g20_classic", "--planners astar --runs 1 --db", db)
    assert code == 0, err
    code, _, err = run_cli(capsys, "report", db, "--out", folder / "rep")
    assert_input_error(code, err, "report folder", "cannot write in")
    code, _, err = run_cli(capsys, "report", db, "--plannerarena", folder / "a.db")
    assert_input_error(code, err, "Planner Arena database file", "cannot be written")


def test_the_output_checks_leave_what_they_probe_as_it_was(tmp_path):
    existing = tmp_path / "r.json"
    existing.write_text("keep me")
    assert check_output_file(existing, "JSON") == existing and existing.read_text() == "keep me"
    new = tmp_path / "new.json"
    assert check_output_file(new, "JSON") == new and not new.exists()
    assert check_output_folder(tmp_path / "rep", "report folder") == tmp_path / "rep"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.json"]  # no probe left behind
    with pytest.raises(InputError, match="directory .* does not exist"):
        check_output_file(tmp_path / "no" / "r.json", "JSON")
    with pytest.raises(InputError, match="is a directory"):
        check_output_file(tmp_path, "JSON")
    with pytest.raises(InputError, match="exists and is not a folder"):
        check_output_folder(existing, "report folder")


def test_a_fifo_is_refused_as_a_map_and_as_an_output(capsys, fifo):
    code, out, err = run_cli(capsys, "plan", fifo, "--start 0,0 --goal 1,1")  # would block reading
    assert_input_error(code, err, f"map file {fifo} is a FIFO (named pipe)")
    with pytest.raises(InputError, match="is a FIFO"):
        bcaco.load_map(fifo)
    with pytest.raises(InputError, match="is a FIFO"):
        check_input_file(fifo, "map file")
    with pytest.raises(InputError, match="is a FIFO \\(named pipe\\) with no reader, not a regular file"):
        check_output_file(fifo, "JSON")  # writing would wait for a reader
    with pytest.raises(InputError, match="is a FIFO \\(named pipe\\), not a regular file"):
        check_output_file(fifo, "path bag", stream=False)
    reader = os.open(fifo, os.O_RDONLY | os.O_NONBLOCK)  # a pipe with a reader, as `--json >(jq .)` gives
    try:
        assert check_output_file(fifo, "JSON") == fifo
    finally:
        os.close(reader)
    check_input_file(fifo.parent, "map folder")  # a folder is no special file


@pytest.mark.parametrize("value", [None, 3, 2.5, ["a.txt"]])
def test_load_map_names_a_wrong_type(value):
    with pytest.raises(InputError, match=f"map must be a path, .* got {type(value).__name__}"):
        bcaco.load_map(value)


def test_an_image_too_large_for_pillow_meets_the_memory_limit(capsys, tmp_path):
    bomb = tmp_path / "bomb.pgm"
    bomb.write_bytes(b"P5\n200000 200000\n255\n")  # a header of 4e10 pixels, no data
    with pytest.raises(MemoryLimitError, match=r"40000000000 px.*raise memory_limit=") as info:
        bcaco.load_map(bomb)
    assert "--memory-limit" not in str(info.value)  # the API names its parameter
    code, _, err = run_cli(capsys, "plan", bomb, "--start 0,0 --goal 1,1")
    assert_input_error(code, err, "40000000000 px", "above the memory limit", "raise --memory-limit")
    code, _, err = run_cli(capsys, "plan", bomb, "--start 0,0 --goal 1,1 --memory-limit none")
    assert_input_error(code, err, "40000000000 pixels, more than Pillow decodes safely")


def test_error_lines_spell_library_parameters_as_flags():
    exc = InputError("map x has no resolution (give resolution=); raise memory_limit=, or cells=")
    assert error_line(exc) == "map x has no resolution (give --resolution); raise --memory-limit, or --cells"
    assert error_line(InputError("collision=gppc needs vertices=corners")) == (
        "collision=gppc needs vertices=corners"  # values, and parameters without a flag, stay
    )
    assert error_line(InputError("resolution=0.05 is fine")) == "resolution=0.05 is fine"


def test_a_search_cut_by_its_time_limit_says_so_with_its_own_exit_code(capsys, tmp_path):
    big = tmp_path / "big.npy"
    np.save(big, bcaco.maps.synthetic.random_map(1500, 0.2, 1).occupancy.astype(np.uint8))
    code, out, err = run_cli(
        capsys, "plan", big, "--start 0,0 --goal 1499,1499 --planner theta-star --time-limit 0.001",
        "--json", tmp_path / "r.json",
    )  # fmt: skip
    assert code == EXIT_STOPPED == 5, err
    assert err.startswith("error: theta-star stopped by the time limit after ") and err.count("\n") == 1
    assert "expansions, no path yet (one may exist: give it a longer --time-limit)" in err
    assert "although one exists" not in err and "--seed" not in err
    assert (tmp_path / "r.json").exists()  # the outputs are still written


def test_dev_null_is_a_streamed_output_but_not_a_moved_one(capsys):
    code, out, err = run_cli(
        capsys,
        "plan",
        "literature:g20_classic",
        "--start 0,0 --goal 19,19 --planner astar",
        "--json",
        os.devnull,
    )
    assert code == 0, err
    assert "length" in out
    with pytest.raises(InputError, match="path bag file /dev/null is a character device, not a regular file"):
        check_output_file(os.devnull, "path bag", stream=False)
