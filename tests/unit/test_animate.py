"""Recordings and animations (issue 14 item 1): ``record=`` on the planners, ``IterationInfo.best_path``,
``bcaco.viz.animate`` and ``bcaco plan --animate``."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

import bcaco
from bcaco.planners import path_length
from bcaco.planners.record import RECORD_FRAMES, sampled_iterations
from bcaco.viz import animate
from bcaco.viz.animate import BEST_COLOR, MAX_FRAMES, frame_data
from tests.helpers import assert_input_error
from tests.helpers import run_cli as run

G20 = bcaco.maps.literature("g20_classic")
ACO = ("bc-aco", "aco", "iaco", "tdi-msaco")


def plan(planner, **kw):
    kw.setdefault("seed", 2)
    return bcaco.plan(G20, (0, 0), (19, 19), planner=planner, collision="touch", **kw)


@pytest.mark.parametrize("planner", ACO)
def test_recording_changes_nothing_and_keeps_the_best_path_per_iteration(planner):
    plain = plan(planner, iterations=12)
    assert plain.recording is None
    for mode in ("best", "walks"):
        r = plan(planner, iterations=12, record=mode)
        assert (r.path, r.history, r.stats["lost_ants"]) == (
            plain.path,
            plain.history,
            plain.stats["lost_ants"],
        )
        rec = r.recording
        assert (
            rec.mode == mode
            and rec.kind == "colony"
            and [f.iteration for f in rec.frames] == list(range(1, 13))
        )
        for f in rec.frames:  # each frame's best-so-far path is a real path of that length
            assert f.best_length == r.history[f.iteration - 1]
            if f.best >= 0:
                assert rec.best_path(f)[0] == (0, 0) and rec.best_path(f)[-1] == (19, 19)
                assert path_length(rec.best_path(f)) == pytest.approx(f.best_length, rel=1e-12)
        assert rec.best_path(-1) == r.path
        walks = sum(len(f.walks) for f in rec.frames)
        assert (walks > 0) == (mode == "walks")
        if mode == "walks":
            assert all(len(f.fields) == len(rec.field_names) for f in rec.frames)
            assert r.stats["memory_bytes"] > plain.stats["memory_bytes"]  # the recording is in the estimate
            assert rec.nbytes < r.stats["memory_bytes"] - plain.stats["memory_bytes"]


def test_bcaco_walks_are_complete_walks_and_the_indices_are_snapshots():
    r = plan("bc-aco", iterations=8, record="walks")
    rec = r.recording
    assert rec.field_names == ("SE", "ES")
    for f in rec.frames:
        forward = [w for pop, w in f.walks if pop == 0]
        reverse = [w for pop, w in f.walks if pop == 1]
        assert forward and reverse
        for w in forward:
            assert rec.cells(w)[0] == (0, 0) and rec.cells(w)[-1] == (19, 19)
        for w in reverse:
            assert rec.cells(w)[0] == (19, 19) and rec.cells(w)[-1] == (0, 0)
        se = rec.field_grid(f, "SE")
        assert se[0, 0] == 0 and np.isnan(se[G20.occupancy]).all()
    # the indices only fall: a later snapshot is never above an earlier one where both are finite
    first, last = (rec.field_grid(k, "ES") for k in (0, -1))
    both = np.isfinite(first) & np.isfinite(last)
    assert (last[both] <= first[both] + 1e-5).all() and np.isfinite(last).sum() >= np.isfinite(first).sum()


def test_long_runs_keep_at_most_the_frame_budget():
    ks = sampled_iterations(1000)
    assert len(ks) == RECORD_FRAMES and ks[0] == 1 and ks[-1] == 1000
    r = plan("aco", iterations=1000, ants=4, record="walks")
    assert len(r.recording.frames) == RECORD_FRAMES
    stopped = plan("bc-aco", iterations=1000, ants=6, patience=3, record="best")  # stops early
    frames = stopped.recording.frames
    assert frames[-1].iteration == stopped.iterations and len(frames) <= RECORD_FRAMES + 1
    assert stopped.recording.best_path(-1) == stopped.path


def test_iteration_info_carries_the_best_so_far_path():
    seen = []
    r = plan("bc-aco", iterations=10, callback=seen.append)
    assert [i.iteration for i in seen] == list(range(1, 11))
    for info in seen:
        assert info.best_path is not None and path_length(info.best_path) == pytest.approx(info.best_length)
    assert seen[-1].best_path == r.path
    seen.clear()
    bcaco.plan(G20, (0, 0), (19, 19), planner="astar", callback=seen.append)
    assert seen[0].best_path == bcaco.plan(G20, (0, 0), (19, 19), planner="astar").path


@pytest.mark.parametrize("bad", ["all", 1, True])
def test_record_is_checked(bad):
    with pytest.raises(bcaco.InputError, match="record must be one of none, best, walks"):
        plan("astar", record=bad)


def _best_pixel(anim, path):
    """A pixel in the middle of the best path's longest segment, away from the start and goal markers."""
    xy = np.array([(c + 0.5, r + 0.5) for r, c in path])
    k = int(np.argmax(np.hypot(*np.diff(xy, axis=0).T)))
    mid = (xy[k] + xy[k + 1]) / 2
    return anim.to_pixel(*mid)


def test_animation_of_bcaco_ends_on_the_result_path(tmp_path):
    r = plan("bc-aco", seed=1, record="walks")
    out = tmp_path / "run.gif"
    anim = animate(r, G20, out)
    assert len(anim.frames) == r.iterations == 50
    assert [f.iteration for f in anim.frames] == list(range(1, 51))
    assert anim.frames[-1].best_path == r.path  # what the last frame draws is the result's path
    assert anim.frames[-1].walks and set(anim.frames[-1].fields) == {"SE", "ES"}
    img = anim.rgba(-1)
    col, row = _best_pixel(anim, r.path)
    want = np.array([int(BEST_COLOR[i : i + 2], 16) for i in (1, 3, 5)])
    assert np.abs(img[row, col, :3].astype(int) - want).max() <= 12, img[row, col]
    assert out.stat().st_size <= 5 * 2**20
    with Image.open(out) as gif:
        assert gif.n_frames == 50
        gif.seek(49)
        last = np.asarray(gif.convert("RGB"))
    assert np.abs(last[row, col].astype(int) - want).max() <= 24  # the GIF's palette is close


def test_long_runs_are_sampled_to_the_frame_limit():
    r = plan("iaco", iterations=300, ants=5, record="walks")
    frames = frame_data(r)
    assert len(frames) == MAX_FRAMES
    assert frames[0].iteration == 1 and frames[-1].iteration == 300 and frames[-1].best_path == r.path
    seven = [f.iteration for f in frame_data(r, 7)]
    assert len(seven) == 7 and seven == sorted(seven) and (seven[0], seven[-1]) == (1, 300)


def test_html_is_an_offline_player(tmp_path):
    r = plan("aco", iterations=6, record="walks")
    animate(r, G20, tmp_path / "run.html")
    page = (tmp_path / "run.html").read_text()
    assert page.count("data:image/png;base64") == 6
    assert "<script src" not in page and "https://" not in page and "http://" not in page


@pytest.mark.parametrize("planner", ["astar", "theta-star", "exact"])
def test_search_animation_grows_the_closed_set_then_shows_the_path(planner):
    r = plan(planner, record="best")
    rec = r.recording
    assert rec.kind == "search" and len(rec.order) == r.stats["expanded"]
    cells = rec.order_cells()
    assert tuple(cells[0]) == (0, 0) and tuple(cells[-1]) == (19, 19)  # the goal is expanded last
    assert not G20.occupancy[cells[:, 0], cells[:, 1]].any()
    anim = animate(r, G20)
    counts = [f.expanded for f in anim.frames]
    assert counts == sorted(counts) and counts[-1] == r.stats["expanded"] and len(counts) <= MAX_FRAMES
    assert [f.best_path for f in anim.frames[:-1]] == [None] * (len(counts) - 1)
    assert anim.frames[-1].best_path == r.path


def test_animate_refuses_what_it_cannot_draw(tmp_path):
    with pytest.raises(bcaco.InputError, match="no recording; plan with record='walks'"):
        animate(plan("astar"), G20)
    rec = plan("astar", record="best")
    with pytest.raises(bcaco.InputError, match="unknown format '.avi'"):
        animate(rec, G20, tmp_path / "x.avi")
    with pytest.raises(bcaco.InputError, match="does not exist"):
        animate(rec, G20, tmp_path / "nowhere" / "x.gif")


def test_cli_animate(capsys, tmp_path):
    out = tmp_path / "run.gif"
    code, stdout, err = run(
        capsys, "plan literature:g20_classic --start 0,0 --goal 19,19 --collision touch --seed 3",
        "--param iterations=10 --animate", out,
    )  # fmt: skip
    assert code == 0, err
    assert f"animation         {out} (10 frames)" in stdout
    with Image.open(out) as gif:
        assert gif.n_frames == 10
    code, _, err = run(
        capsys, "plan literature:g20_classic --start 0,0 --goal 19,19 --animate", tmp_path / "a.png"
    )
    assert_input_error(code, err, "unknown format '.png'")
