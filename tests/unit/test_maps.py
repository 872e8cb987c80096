"""Map model and readers: GridMap conventions (SPEC §1), text / .npy / MovingAI readers, bundled maps."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from bcaco.errors import InputError
from bcaco.maps import (
    LITERATURE,
    GridMap,
    bag_source,
    literature,
    literature_info,
    load_map,
    parse_movingai_map,
    parse_text_grid,
    read_image,
    read_movingai_map,
    read_npy,
    read_ros_yaml,
    read_scen,
    read_txt,
    registry,
    ros_map,
)
from bcaco.maps.bag_source import is_bag
from tests.helpers import shared_data

# Obstacle counts from the table in src/bcaco/maps/data/literature/README.md.
LITERATURE_OBSTACLES = {
    "g20_classic": 118,
    "g20_changerc77": 75,
    "g20_winsleo_traditional": 51,
    "g20_winsleo_improved": 112,
    "g30_pso": 226,
}


def write(tmp_path, name: str, text: str):
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return p


def as_int(m: GridMap) -> list[list[int]]:
    return m.occupancy.astype(int).tolist()


# ---------------------------------------------------------------------------------------------
# Text grids
# ---------------------------------------------------------------------------------------------


class TestTextReader:
    def test_with_spaces(self, tmp_path):
        m = read_txt(write(tmp_path, "a.txt", "0 1 0\n0 0 1\n"))
        assert as_int(m) == [[0, 1, 0], [0, 0, 1]]
        assert m.shape == (2, 3) and m.name == "a"
        assert m.resolution is None and m.origin is None

    def test_without_spaces(self, tmp_path):
        m = read_txt(write(tmp_path, "b.txt", "010\n001\n"))
        assert as_int(m) == [[0, 1, 0], [0, 0, 1]]

    def test_symbols(self, tmp_path):
        m = read_txt(write(tmp_path, "c.txt", "#.@\n..#\n"))
        assert as_int(m) == [[1, 0, 1], [0, 0, 1]]

    def test_tabs_commas_crlf_and_blank_lines(self, tmp_path):
        m = read_txt(write(tmp_path, "d.txt", "0,1\t0\r\n\r\n1, 0 ,0\r\n\n"))
        assert as_int(m) == [[0, 1, 0], [1, 0, 0]]

    def test_utf8_bom(self, tmp_path):
        p = tmp_path / "bom.txt"
        p.write_bytes("\ufeff01\n10\n".encode())
        assert as_int(read_txt(p)) == [[0, 1], [1, 0]]

    def test_row_zero_is_first_line(self, tmp_path):
        m = read_txt(write(tmp_path, "e.txt", "1000\n0000\n0001\n"))
        assert not m.is_free((0, 0)) and not m.is_free((2, 3)) and m.is_free((1, 0))

    def test_ragged_rows_name_the_line(self, tmp_path):
        p = write(tmp_path, "r.txt", "000\n000\n\n00\n")
        with pytest.raises(InputError) as ei:
            read_txt(p)
        msg = str(ei.value)
        assert "line 4" in msg and "r.txt" in msg
        assert "2" in msg and "3" in msg  # the two widths

    def test_bad_character_names_line_and_character(self, tmp_path):
        p = write(tmp_path, "x.txt", "000\n0x0\n")
        with pytest.raises(InputError) as ei:
            read_txt(p)
        msg = str(ei.value)
        assert "line 2" in msg and "'x'" in msg and "x.txt" in msg

    @pytest.mark.parametrize("text", ["", "\n\n", "   \n\t\n"])
    def test_empty_file(self, tmp_path, text):
        with pytest.raises(InputError, match="empty"):
            read_txt(write(tmp_path, "empty.txt", text))

    def test_missing_file(self, tmp_path):
        with pytest.raises(InputError, match="not found"):
            read_txt(tmp_path / "nope.txt")
        with pytest.raises(InputError, match="not found"):
            load_map(tmp_path / "nope.txt")

    def test_binary_file_refused(self, tmp_path):
        p = tmp_path / "bin.txt"
        p.write_bytes(b"\xff\xfe\x00\x01")
        with pytest.raises(InputError):
            read_txt(p)

    def test_parse_text_grid_doctest_case(self):
        assert parse_text_grid("0 1\n..").astype(int).tolist() == [[0, 1], [0, 0]]

    def test_load_map_dispatches_by_extension(self, tmp_path):
        p = write(tmp_path, "UPPER.TXT", "01\n")
        assert as_int(load_map(p)) == [[0, 1]]
        assert as_int(load_map(str(p))) == [[0, 1]]

    def test_load_map_returns_gridmap_as_is(self):
        m = GridMap([[0]])
        assert load_map(m) is m

    def test_unknown_extension_lists_known_ones(self, tmp_path):
        p = write(tmp_path, "map.xyz", "0\n")
        with pytest.raises(InputError) as ei:
            load_map(p)
        msg = str(ei.value)
        assert ".xyz" in msg
        for ext in (".txt", ".npy", ".map"):
            assert ext in msg


# ---------------------------------------------------------------------------------------------
# The readers' registry
# ---------------------------------------------------------------------------------------------


class TestRegistry:
    def test_every_format_is_an_entry(self):
        assert set(registry.READERS) == {
            *(".txt", ".npy", ".map", ".png", ".pgm", ".bmp", ".jpg", ".jpeg", ".yaml", ".yml"),
            *(".mcap", ".db3", registry.DIRECTORY),
        }
        assert set(registry.SCHEMES) == {"literature", "ros"}
        assert registry.READERS[".txt"] is read_txt and registry.READERS[".png"] is read_image
        assert registry.READERS[".yaml"] is read_ros_yaml and registry.SCHEMES["ros"] is ros_map
        for key in (".mcap", ".db3", registry.DIRECTORY):
            assert registry.READERS[key] is bag_source.read_bag

    def test_bags_by_extension_and_as_directories(self, tmp_path):
        (tmp_path / "rosbag").mkdir()
        (tmp_path / "grid.txt").mkdir()
        for bag in ("run.mcap", "RUN.DB3", tmp_path / "rosbag", tmp_path / "missing.mcap"):
            assert is_bag(bag), bag
        for other in (
            "map.txt",
            tmp_path / "grid.txt",
            tmp_path / "missing",
            "ros:tb3_sandbox",
            "literature:g30_pso",
        ):
            assert not is_bag(other), other
        assert registry.find_reader(tmp_path / "grid.txt") is read_txt  # a directory named like a map file
        assert registry.find_reader("map.xyz") is None

    def test_a_new_format_is_one_entry(self, monkeypatch, tmp_path):
        calls = []

        def reader(target, **options):
            calls.append((target, options))
            return GridMap([[0, 1]], name="made")

        monkeypatch.setitem(registry.READERS, ".made", reader)
        monkeypatch.setitem(registry.SCHEMES, "made", reader)
        assert as_int(load_map(tmp_path / "a.MADE", level=2)) == [[0, 1]]
        assert load_map("made:thing").name == "made"
        assert calls == [(tmp_path / "a.MADE", {"level": 2}), ("thing", {})]


# ---------------------------------------------------------------------------------------------
# .npy
# ---------------------------------------------------------------------------------------------


class TestNpyReader:
    def test_2d_int(self, tmp_path):
        p = tmp_path / "a.npy"
        np.save(p, np.array([[0, 2], [0, 0]], dtype=np.int32))
        m = read_npy(p)
        assert as_int(m) == [[0, 1], [0, 0]]
        assert load_map(p) == m

    def test_2d_bool(self, tmp_path):
        p = tmp_path / "b.npy"
        arr = np.array([[True, False, False]])
        np.save(p, arr)
        assert as_int(read_npy(p)) == [[1, 0, 0]]

    def test_3d_refused(self, tmp_path):
        p = tmp_path / "c.npy"
        np.save(p, np.zeros((2, 2, 2)))
        with pytest.raises(InputError, match="2-D") as ei:
            read_npy(p)
        assert "(2, 2, 2)" in str(ei.value)

    def test_missing(self, tmp_path):
        with pytest.raises(InputError, match="not found"):
            read_npy(tmp_path / "missing.npy")

    def test_not_npy(self, tmp_path):
        p = write(tmp_path, "junk.npy", "hello")
        with pytest.raises(InputError):
            read_npy(p)

    def test_nan_refused(self, tmp_path):
        p = tmp_path / "nan.npy"
        np.save(p, np.array([[0.0, np.nan]]))
        with pytest.raises(InputError, match="NaN"):
            read_npy(p)


# ---------------------------------------------------------------------------------------------
# MovingAI .map and .scen
# ---------------------------------------------------------------------------------------------

MOVINGAI = "type octile\nheight 3\nwidth 4\nmap\n.GS@\nOTW.\n....\n"


class TestMovingAI:
    def test_header_and_symbols(self, tmp_path):
        m = read_movingai_map(write(tmp_path, "m.map", MOVINGAI))
        assert m.shape == (3, 4) and m.name == "m"
        assert as_int(m) == [[0, 0, 0, 1], [1, 1, 1, 0], [0, 0, 0, 0]]
        assert load_map(tmp_path / "m.map") == m

    def test_header_case_and_crlf(self):
        text = MOVINGAI.replace("type", "Type").replace("\n", "\r\n")
        assert parse_movingai_map(text).shape == (3, 4)

    def test_wrong_row_width_names_line(self, tmp_path):
        p = write(tmp_path, "w.map", "type octile\nheight 2\nwidth 3\nmap\n...\n....\n")
        with pytest.raises(InputError) as ei:
            read_movingai_map(p)
        msg = str(ei.value)
        assert "line 6" in msg and "width 3" in msg and "w.map" in msg

    def test_too_few_rows(self, tmp_path):
        # The message cannot point at a line that is not there: it names the file, the header's height
        # and how many rows were found.
        p = write(tmp_path, "f.map", "type octile\nheight 3\nwidth 2\nmap\n..\n..\n")
        with pytest.raises(InputError) as ei:
            read_movingai_map(p)
        msg = str(ei.value)
        assert "f.map" in msg and "height 3" in msg and "2 rows" in msg

    def test_too_many_rows_names_line(self):
        with pytest.raises(InputError, match="line 7"):
            parse_movingai_map("type octile\nheight 2\nwidth 2\nmap\n..\n..\n..\n")

    def test_bad_symbol_names_line_and_character(self):
        with pytest.raises(InputError) as ei:
            parse_movingai_map("type octile\nheight 2\nwidth 2\nmap\n..\n.x\n", "s.map")
        msg = str(ei.value)
        assert "line 6" in msg and "'x'" in msg and "s.map" in msg

    def test_bad_header_line(self):
        with pytest.raises(InputError, match="line 2"):
            parse_movingai_map("type octile\nfoo 3\nwidth 2\nmap\n..\n")

    @pytest.mark.parametrize("value", ["x", "0", "-3"])
    def test_bad_height(self, value):
        with pytest.raises(InputError, match="height"):
            parse_movingai_map(f"type octile\nheight {value}\nwidth 2\nmap\n..\n")

    def test_no_map_line(self):
        with pytest.raises(InputError, match="'map'"):
            parse_movingai_map("type octile\nheight 1\nwidth 1\n")

    def test_missing_file(self, tmp_path):
        with pytest.raises(InputError, match="not found"):
            read_movingai_map(tmp_path / "none.map")


class TestScen:
    def test_hand_written(self, tmp_path):
        text = "version 1\n3\tm.map\t10\t8\t2\t5\t7\t1\t6.82842712\n"
        (q,) = read_scen(write(tmp_path, "m.scen", text))
        assert q.bucket == 3 and q.map_name == "m.map" and (q.width, q.height) == (10, 8)
        assert q.start == (5, 2) and q.goal == (1, 7)  # (row, col) = (y, x)
        assert q.optimal_length == pytest.approx(6.82842712)

    def test_wrong_field_count(self, tmp_path):
        p = write(tmp_path, "bad.scen", "version 1\n0\tm.map\t8\t8\t0\t0\t1\t0\n")
        with pytest.raises(InputError, match="line 2"):
            read_scen(p)

    def test_non_numeric(self, tmp_path):
        p = write(tmp_path, "bad.scen", "version 1\n0\tm.map\t8\t8\ta\t0\t1\t0\t1.0\n")
        with pytest.raises(InputError, match="line 2"):
            read_scen(p)

    def test_shared_empty_8_8(self):
        p = shared_data("movingai", "mapf", "empty-8-8", "empty-8-8-even-1.scen")
        qs = read_scen(p)
        assert len(qs) == 32
        # File lines: "0 empty-8-8.map 8 8 0 0 1 0 1.0", "0 ... 5 3 5 6 3.0", "1 ... 1 7 6 4 6.24264069"
        assert (qs[0].bucket, qs[0].map_name, qs[0].start, qs[0].goal) == (0, "empty-8-8.map", (0, 0), (0, 1))
        assert qs[0].optimal_length == pytest.approx(1.0)
        assert (qs[1].start, qs[1].goal, qs[1].optimal_length) == ((3, 5), (6, 5), pytest.approx(3.0))
        assert (qs[2].bucket, qs[2].start, qs[2].goal) == (1, (7, 1), (4, 6))
        assert qs[2].optimal_length == pytest.approx(6.24264069)
        m = load_map(p.with_name("empty-8-8.map"))
        assert m.shape == (8, 8) and m.obstacle_count == 0
        for q in qs:
            assert (q.width, q.height) == (8, 8)
            # On an empty map the optimum is the octile distance.
            dr, dc = abs(q.start[0] - q.goal[0]), abs(q.start[1] - q.goal[1])
            octile = max(dr, dc) + (math.sqrt(2) - 1) * min(dr, dc)
            assert q.optimal_length == pytest.approx(octile, abs=1e-6)


# ---------------------------------------------------------------------------------------------
# Bundled literature maps
# ---------------------------------------------------------------------------------------------


class TestLiterature:
    def test_load_map_literature_prefix(self):
        shared = read_txt(shared_data("literature_maps", "g20_classic_xuedidi.txt"))
        m = load_map("literature:g20_classic")
        assert m == shared and m.shape == (20, 20)
        assert m.name == "g20_classic"

    @pytest.mark.parametrize("name", sorted(LITERATURE_OBSTACLES))
    def test_bundled_equals_shared_copy(self, name):
        info = literature_info(name)
        shared = read_txt(shared_data("literature_maps", info.filename))
        m = literature(name)
        assert m == shared
        assert m.obstacle_count == LITERATURE_OBSTACLES[name]

    def test_every_bundled_map_has_a_count(self):
        assert set(LITERATURE) == set(LITERATURE_OBSTACLES)

    def test_aliases(self):
        assert literature("g20_classic_xuedidi") == literature("g20_classic")
        assert literature("g20_classic.txt") == literature("g20_classic")

    def test_start_goal_free(self):
        for name in LITERATURE:
            info, m = literature_info(name), literature(name)
            assert m.is_free(info.start) and m.is_free(info.goal)

    def test_unknown_name_lists_bundled(self):
        with pytest.raises(InputError) as ei:
            load_map("literature:nope")
        assert "g20_classic" in str(ei.value) and "nope" in str(ei.value)


# ---------------------------------------------------------------------------------------------
# GridMap
# ---------------------------------------------------------------------------------------------


class TestGridMap:
    def test_basic(self):
        m = GridMap([[0, 1, 0], [0, 0, 0]])
        assert m.shape == (2, 3) and (m.height, m.width) == (2, 3)
        assert m.free_count == 5 and m.obstacle_count == 1
        assert m.is_free((0, 0)) and not m.is_free((0, 1))
        assert not m.is_free((2, 0)) and not m.is_free((-1, 0)) and not m.in_bounds((0, 3))
        assert m.free_cells().tolist() == [[0, 0], [0, 2], [1, 0], [1, 1], [1, 2]]
        assert m.occupancy.dtype == bool

    @pytest.mark.parametrize("bad", [[], [[]], [0, 1], np.zeros((2, 2, 2))])
    def test_bad_shapes(self, bad):
        with pytest.raises(InputError):
            GridMap(bad)

    @pytest.mark.parametrize("res", [0, -1.0, math.nan, math.inf])
    def test_bad_resolution(self, res):
        with pytest.raises(InputError, match="resolution"):
            GridMap([[0]], resolution=res)

    def test_bad_origin(self):
        with pytest.raises(InputError, match="origin"):
            GridMap([[0]], resolution=1.0, origin=(1.0,))

    def test_setattr_raises(self):
        m = GridMap([[0]])
        with pytest.raises(AttributeError):
            m.resolution = 1.0  # type: ignore[misc]
        with pytest.raises(AttributeError):
            m.foo = 1  # type: ignore[attr-defined]

    def test_occupancy_not_writeable(self):
        m = GridMap([[0, 0]])
        assert not m.occupancy.flags.writeable
        with pytest.raises(ValueError):
            m.occupancy[0, 0] = True
        assert m.is_free((0, 0))

    def test_occupancy_cannot_be_made_writeable(self):
        m = GridMap([[0, 0]])
        with pytest.raises(ValueError):
            m.occupancy.setflags(write=True)

    def test_input_is_copied(self):
        arr = np.zeros((2, 2), dtype=bool)
        m = GridMap(arr)
        arr[0, 0] = True
        assert m.is_free((0, 0))

    def test_equality_and_hash_by_content(self):
        a = GridMap([[0, 1], [0, 0]], name="a")
        b = GridMap(np.array([[False, True], [False, False]]), name="b")
        assert a == b and hash(a) == hash(b) and a.key == b.key
        assert len({a, b}) == 1
        c = GridMap([[0, 1], [1, 0]])
        assert a != c and a.key != c.key
        assert a != GridMap([[0, 1, 0, 0]])  # same cells, other shape
        assert a != a.with_(resolution=0.1)
        assert a != "not a map"

    def test_with_(self):
        a = GridMap([[0, 1], [0, 0]], name="a")
        b = a.with_(resolution=0.05, origin=(-10, -10))
        assert b.resolution == 0.05 and b.origin == (-10.0, -10.0, 0.0)
        assert b.name == "a" and np.array_equal(a.occupancy, b.occupancy)
        assert a.resolution is None  # the original is unchanged
        c = b.with_(occupancy=np.zeros((2, 2)))
        assert c.obstacle_count == 0 and c.resolution == 0.05
        assert a.with_(name="z").name == "z"

    def test_resolution_without_origin(self):
        m = GridMap([[0]], resolution=0.5)
        assert m.origin == (0.0, 0.0, 0.0)

    def test_cell_center(self):
        assert GridMap.cell_center((0, 0)) == (0.5, 0.5)
        assert GridMap.cell_center((2, 5)) == (5.5, 2.5)  # (row, col) -> (x, y)

    def test_point_to_cell(self):
        m = GridMap(np.zeros((4, 6)))
        assert m.point_to_cell((5.5, 2.5)) == (2, 5)
        assert m.point_to_cell((0.0, 0.0)) == (0, 0)
        assert m.point_to_cell((1.0, 2.0)) == (2, 1)  # shared edges go right/down
        assert m.point_to_cell((0.999, 1.999)) == (1, 0)

    def test_world_conversions_exact_numbers(self):
        # H = 4, res = 0.05, origin (-10, -10): world = origin + res * (x, H - y).
        m = GridMap(np.zeros((4, 6)), resolution=0.05, origin=(-10.0, -10.0))
        assert m.point_to_world((0.0, 4.0)) == pytest.approx((-10.0, -10.0))  # lower-left corner
        assert m.point_to_world((6.0, 0.0)) == pytest.approx((-9.7, -9.8))  # upper-right corner
        assert m.cell_to_world((0, 0)) == pytest.approx((-9.975, -9.825))
        assert m.cell_to_world((3, 5)) == pytest.approx((-9.725, -9.975))
        assert m.world_to_point((-9.725, -9.975)) == pytest.approx((5.5, 3.5))
        assert m.world_to_cell((-9.975, -9.825)) == (0, 0)
        pts = m.points_to_world(np.array([[0.5, 0.5], [5.5, 3.5]]))
        assert pts.shape == (2, 2)
        assert np.allclose(pts, [[-9.975, -9.825], [-9.725, -9.975]], rtol=0, atol=1e-12)

    def test_world_conversion_binary_exact(self):
        # With a dyadic resolution every number is exact in floating point.
        m = GridMap(np.zeros((8, 3)), resolution=0.25, origin=(1.5, -2.0, 0.7))
        assert m.point_to_world((2.0, 3.0)) == (1.5 + 0.5, -2.0 + 0.25 * 5)
        assert m.world_to_point((2.0, -0.75)) == (2.0, 3.0)
        assert m.origin == (1.5, -2.0, 0.7)  # yaw kept, not applied

    def test_world_cell_roundtrip_every_cell(self):
        m = GridMap(np.zeros((7, 9)), resolution=0.05, origin=(-10.0, -10.0))
        for r in range(7):
            for c in range(9):
                assert m.world_to_cell(m.cell_to_world((r, c))) == (r, c)

    @given(
        x=st.floats(-50, 50, allow_nan=False),
        y=st.floats(-50, 50, allow_nan=False),
        res=st.sampled_from([0.05, 0.1, 0.25, 1.0, 0.037]),
        ox=st.floats(-100, 100, allow_nan=False),
        oy=st.floats(-100, 100, allow_nan=False),
        h=st.integers(1, 500),
    )
    def test_world_point_roundtrip(self, x, y, res, ox, oy, h):
        m = GridMap(np.zeros((h, 1)), resolution=res, origin=(ox, oy))
        wx, wy = m.point_to_world((x, y))
        x2, y2 = m.world_to_point((wx, wy))
        assert x2 == pytest.approx(x, abs=1e-7) and y2 == pytest.approx(y, abs=1e-7)
        assert m.world_to_point(m.point_to_world((x, y))) == pytest.approx((x, y), abs=1e-7)

    @given(r=st.integers(0, 299), c=st.integers(0, 299), ox=st.floats(-1e3, 1e3), oy=st.floats(-1e3, 1e3))
    def test_world_to_cell_of_centre(self, r, c, ox, oy):
        m = GridMap(np.zeros((300, 300), dtype=bool), resolution=0.05, origin=(ox, oy))
        assert m.world_to_cell(m.cell_to_world((r, c))) == (r, c)

    def test_no_resolution_world_conversion_raises(self):
        m = GridMap([[0, 0]], name="plain")
        for call in (
            lambda: m.point_to_world((0.5, 0.5)),
            lambda: m.world_to_point((0.0, 0.0)),
            lambda: m.cell_to_world((0, 0)),
            lambda: m.world_to_cell((0.0, 0.0)),
            lambda: m.points_to_world(np.zeros((1, 2))),
        ):
            with pytest.raises(InputError, match="resolution"):
                call()

    def test_repr_mentions_size(self):
        assert "3x2" in repr(GridMap(np.zeros((2, 3))))  # width x height, as every printed size
