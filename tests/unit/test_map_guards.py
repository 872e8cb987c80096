"""Issue 15 items 7 and 8 (maps): sizes a file claims are checked before anything that size is allocated,
and ``.scen`` files are read only in the version whose fields we know, with their cells checked."""

from __future__ import annotations

import struct
import zlib

import numpy as np
import pytest

from bcaco.errors import InputError, MemoryLimitError
from bcaco.maps import GridMap, load_map, parse_movingai_map, read_scen
from bcaco.maps.image import pixels_memory_estimate, read_image, read_pixels
from tests.helpers import assert_input_error
from tests.helpers import run_cli as run


def test_movingai_header_claiming_a_huge_size_is_refused_before_allocating():
    text = "type octile\nheight 99999999\nwidth 99999999\nmap\n..\n"
    with pytest.raises(
        InputError, match=r"header says height 99999999 and width 99999999 .* only 1 row, 2 characters"
    ):
        parse_movingai_map(text, "huge.map")


def test_a_header_within_the_files_size_still_gets_the_per_line_checks():
    with pytest.raises(InputError, match="line 6: row has 4 cells, header says width 2"):
        parse_movingai_map("type octile\nheight 3\nwidth 2\nmap\n..\n....\n")


def test_cli_huge_movingai_header_is_bad_input(capsys, tmp_path):
    m = tmp_path / "huge.map"
    m.write_text("type octile\nheight 99999999\nwidth 99999999\nmap\n..\n")
    code, _, err = run(capsys, "plan", m, "--start 0,0 --goal 0,1")
    assert_input_error(code, err, "huge.map", "header says height 99999999")


def png_header_only(path, width, height, colour_type=0):
    """A PNG whose header declares ``width`` × ``height`` pixels and whose data is a stub (never decoded)."""

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    ihdr = struct.pack(">IIBBBBB", width, height, 8, colour_type, 0, 0, 0)
    body = chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(b"\0" * 16)) + chunk(b"IEND", b"")
    path.write_bytes(b"\x89PNG\r\n\x1a\n" + body)
    return path


def test_a_9000_squared_png_is_refused_from_its_header(tmp_path):
    p = png_header_only(tmp_path / "big.png", 9000, 9000)
    with pytest.raises(MemoryLimitError, match=r"big.png \(9000x9000 px, width x height\) would need about"):
        read_pixels(p)
    with pytest.raises(MemoryLimitError):
        load_map(p)  # the reader's default limit is the planners' default (2 GiB)


def test_the_pixel_estimate_is_checked_against_the_given_limit(tmp_path):
    p = png_header_only(tmp_path / "rgb.png", 300, 200, colour_type=2)
    need = pixels_memory_estimate(300, 200, "RGB")
    assert need == 300 * 200 * (2 * 3 + 3 * 8 + 17)
    with pytest.raises(MemoryLimitError, match="above the memory limit"):
        read_image(p, memory_limit=need - 1)
    with pytest.raises(InputError, match="cannot read the image"):  # allowed: then decoding finds the stub
        read_image(p, memory_limit=need)


def test_cli_memory_limit_applies_to_images(capsys, tmp_path):
    p = png_header_only(tmp_path / "wide.png", 4000, 3000)
    code, _, err = run(capsys, "plan", p, "--start 0,0 --goal 1,1 --memory-limit 100")
    assert_input_error(
        code, err, "wide.png (4000x3000 px, width x height)", "above the memory limit of 100.0 MiB"
    )


def test_a_real_image_below_the_limit_still_loads(tmp_path):
    from PIL import Image

    Image.fromarray(np.array([[0, 255], [255, 255]], dtype=np.uint8)).save(tmp_path / "ok.png")
    assert read_image(tmp_path / "ok.png").occupancy.tolist() == [[True, False], [False, False]]


# -- .scen ----------------------------------------------------------------------------------------------

LINE = "0\tm.map\t10\t8\t2\t5\t7\t1\t6.82842712\n"


def scen(tmp_path, text):
    p = tmp_path / "m.scen"
    p.write_text(text)
    return p


@pytest.mark.parametrize("first", ["version 2", "version 1.5", "version", "version 1 extra"])
def test_other_scen_versions_are_refused(tmp_path, first):
    with pytest.raises(InputError, match=r"line 1: scenario format .* is not supported \(only 'version 1'\)"):
        read_scen(scen(tmp_path, f"{first}\n{LINE}"))


def test_a_scen_without_version_line_is_refused(tmp_path):
    with pytest.raises(InputError, match="no 'version 1' line first"):
        read_scen(scen(tmp_path, LINE))


def test_an_empty_scen_is_refused(tmp_path):
    with pytest.raises(InputError, match="empty scenario file"):
        read_scen(scen(tmp_path, "\n\n"))


@pytest.mark.parametrize(
    "line, what",
    [
        ("0\tm.map\t10\t8\t10\t5\t7\t1\t6.8\n", "start x=10, y=5"),
        ("0\tm.map\t10\t8\t2\t5\t7\t8\t6.8\n", "goal x=7, y=8"),
        ("0\tm.map\t10\t8\t-1\t5\t7\t1\t6.8\n", "start x=-1, y=5"),
    ],
)
def test_scen_cells_outside_the_declared_size_are_refused(tmp_path, line, what):
    with pytest.raises(InputError, match=f"line 2: {what} is outside the 10x8 map the line declares"):
        read_scen(scen(tmp_path, "version 1\n" + line))


def test_scen_cells_are_checked_against_the_map_when_given(tmp_path):
    p = scen(tmp_path, "version 1\n" + LINE)
    (q,) = read_scen(p, GridMap(np.zeros((8, 10), dtype=bool)))  # fits: 10 wide, 8 high
    assert q.start == (5, 2)
    small = GridMap(np.zeros((5, 10), dtype=bool), name="small")
    with pytest.raises(InputError, match=r"line 2: start x=2, y=5 is outside the map small of 10x5 cells"):
        read_scen(p, small)


def test_scen_version_line_may_follow_blank_lines(tmp_path):
    assert len(read_scen(scen(tmp_path, "\nversion 1\n" + LINE))) == 1
