"""Real maps in: ROS map_server semantics, floor-plan images, world coordinates, bundled ROS maps, writers.

The map_server rule is checked on every map of ``shared/data/ros_maps`` (the occupied / free / unknown
counts must equal that folder's README table) and on small hand-made PGM/PNG images written to
``tmp_path``, one per mode, with ``negate``, alpha and both flavors (ROS 1 map_server, Nav2).
"""

from __future__ import annotations

import doctest
import math
import re

import numpy as np
import pytest
from PIL import Image

import bcaco
from bcaco.errors import InputError
from bcaco.maps import GridMap, load_map, read_image, read_ros_occupancy, read_ros_yaml, ros_map
from bcaco.maps.convert import write_txt
from bcaco.maps.image import otsu_threshold
from bcaco.maps.map_server import ros_map_path, write_ros_map
from tests.helpers import shared_data

ROS_MAPS = ("tb3_sandbox", "depot", "warehouse", "willow-2010-02-18-0.10")


# -- helpers -------------------------------------------------------------------------------------------


def write_pgm(path, values) -> None:
    arr = np.asarray(values, dtype=np.uint8)
    h, w = arr.shape
    path.write_bytes(f"P5\n# test\n{w} {h}\n255\n".encode() + arr.tobytes())


def write_yaml(path, image="m.pgm", **keys) -> None:
    doc = {"image": image, "resolution": 0.05, "origin": [0.0, 0.0, 0.0], "negate": 0}
    doc.update({"occupied_thresh": 0.65, "free_thresh": 0.196})
    doc.update(keys)
    lines = [f"{k}: {v}" for k, v in doc.items() if v is not None]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")


def ros_pgm(tmp_path, values, **keys):
    write_pgm(tmp_path / "m.pgm", values)
    write_yaml(tmp_path / "m.yaml", **keys)
    return tmp_path / "m.yaml"


def readme_table() -> dict[str, dict]:
    """The Summary table of shared/data/ros_maps/README.md: name -> {occupied, free, unknown, ...}."""
    text = shared_data("ros_maps", "README.md").read_text(encoding="utf-8")
    out = {}
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) != 11 or not re.fullmatch(r"[\d,]+", cells[-1]):
            continue
        w, h = (int(v) for v in cells[2].split("x"))
        out[cells[0]] = {
            "width": w,
            "height": h,
            "occupied": int(cells[8].replace(",", "")),
            "free": int(cells[9].replace(",", "")),
            "unknown": int(cells[10].replace(",", "")),
        }
    return out


# -- the README counts ---------------------------------------------------------------------------------


def test_readme_table_is_parsed():
    table = readme_table()
    assert set(ROS_MAPS) | {"hospital_section"} <= set(table)
    assert table["tb3_sandbox"] == {
        "width": 384,
        "height": 384,
        "occupied": 870,
        "free": 7903,
        "unknown": 138683,
    }


@pytest.mark.parametrize("name", ROS_MAPS)
def test_map_server_counts_equal_the_readme(name):
    expected = readme_table()[name]
    occ = read_ros_occupancy(shared_data("ros_maps", f"{name}.yaml"))
    assert occ.shape == (expected["height"], expected["width"])
    assert occ.counts() == {k: expected[k] for k in ("occupied", "free", "unknown")}
    # the masks partition the map
    total = occ.occupied.astype(int) + occ.free.astype(int) + occ.unknown.astype(int)
    assert np.all(total == 1)
    # the Nav2 flavor agrees on these trinary maps
    nav2 = read_ros_occupancy(shared_data("ros_maps", f"{name}.yaml"), flavor="nav2")
    assert nav2.counts() == occ.counts()
    # the planning grid: unknown = obstacle by default, or free
    grid = read_ros_yaml(shared_data("ros_maps", f"{name}.yaml"))
    assert grid.obstacle_count == expected["occupied"] + expected["unknown"]
    assert occ.to_grid() == grid
    opened = read_ros_yaml(shared_data("ros_maps", f"{name}.yaml"), unknown="free")
    assert opened.obstacle_count == expected["occupied"]


def test_metadata_of_the_real_maps():
    g = load_map(shared_data("ros_maps", "warehouse.yaml"))
    assert g.resolution == 0.03 and g.origin == (-15.1, -25.0, 0.0) and g.shape == (1674, 1006)
    g = load_map(shared_data("ros_maps", "tb3_sandbox.yaml"))
    assert g.resolution == 0.05 and g.origin == (-10.0, -10.0, 0.0)


def test_hospital_image_counts_equal_the_readme():
    expected = readme_table()["hospital_section"]
    g = read_image(shared_data("ros_maps", "hospital_section.png"))
    assert g.shape == (expected["height"], expected["width"])
    assert (g.obstacle_count, g.free_count) == (expected["occupied"], expected["free"])
    assert g.resolution is None
    g2 = load_map(shared_data("ros_maps", "hospital_section.png"))
    assert g2 == g


# -- the pixel rule on hand-made images ----------------------------------------------------------------


CUTS = [[0, 89, 90, 150, 204, 205, 206, 254, 255]]


def test_trinary_cutoffs(tmp_path):
    occ = read_ros_occupancy(ros_pgm(tmp_path, CUTS))
    assert occ.data.tolist() == [[100, 100, -1, -1, -1, -1, 0, 0, 0]]
    assert occ.occupied.tolist() == [[True, True] + [False] * 7]
    assert occ.unknown.tolist() == [[False, False, True, True, True, True, False, False, False]]


def test_trinary_free_thresh_025_makes_205_free(tmp_path):
    occ = read_ros_occupancy(ros_pgm(tmp_path, [[191, 192, 205]], free_thresh=0.25))
    assert occ.data.tolist() == [[-1, 0, 0]]


def test_thresholds_are_strict_comparisons(tmp_path):
    # occupied_thresh 0.6 = 153/255 and free_thresh 0.2 = 51/255 exactly: v = 102 gives p = 0.6 (not > 0.6,
    # unknown) and v = 204 gives p = 0.2 (not < 0.2, unknown) under ROS 1's p = (255 - v) / 255
    path = ros_pgm(tmp_path, [[101, 102, 204, 205]], occupied_thresh=0.6, free_thresh=0.2)
    assert read_ros_occupancy(path).data.tolist() == [[100, -1, -1, 0]]
    # Nav2's p = 1 - v/255 is 0.19999999999999996 at v = 204: free there (the one documented difference)
    assert read_ros_occupancy(path, flavor="nav2").data.tolist() == [[100, -1, 0, 0]]


def test_negate_flips_p(tmp_path):
    # negate: p = v / 255; occupied when v/255 > 0.65 (v >= 166), free when v/255 < 0.196 (v <= 49)
    occ = read_ros_occupancy(ros_pgm(tmp_path, [[0, 49, 50, 165, 166, 255]], negate=1))
    assert occ.data.tolist() == [[0, 0, -1, -1, 100, 100]]
    occ_true = read_ros_occupancy(ros_pgm(tmp_path, [[0, 49, 50, 165, 166, 255]], negate="true"))
    assert occ_true.data.tolist() == occ.data.tolist()


def test_grid_orientation_and_frame(tmp_path):
    # a 2x3 image: the top row of the image is row 0 of the grid and the top of the world
    path = ros_pgm(tmp_path, [[0, 254, 254], [254, 254, 0]], resolution=0.5, origin="[1.5, -2.25, 0.3]")
    g = read_ros_yaml(path)
    assert g.occupancy.tolist() == [[True, False, False], [False, False, True]]
    assert g.origin == (1.5, -2.25, 0.3) and g.resolution == 0.5
    # map_server puts pixel (row j, col i) at map index (i, H-1-j), centre origin + res*(i+.5, H-1-j+.5)
    h, w = g.shape
    for j in range(h):
        for i in range(w):
            expected = (1.5 + 0.5 * (i + 0.5), -2.25 + 0.5 * ((h - 1 - j) + 0.5))
            assert g.cell_to_world((j, i)) == pytest.approx(expected, abs=1e-12)
    assert g.point_to_world((0.0, float(h))) == pytest.approx((1.5, -2.25))  # lower-left corner = origin


def test_scale_mode_values_and_lethal_threshold(tmp_path):
    # v = 150: p = 105/255 = 0.4118, ratio = (p - 0.196)/(0.65 - 0.196) = 0.4752
    path = ros_pgm(tmp_path, [[0, 150, 254]], mode="scale")
    ros1 = read_ros_occupancy(path)
    assert ros1.data.tolist() == [[100, 47, 0]]  # ROS 1: int(99 * ratio)
    nav2 = read_ros_occupancy(path, flavor="nav2")
    assert nav2.data.tolist() == [[100, 48, 0]]  # Nav2: rint(100 * ratio)
    assert read_ros_yaml(path).occupancy.tolist() == [[True, False, False]]  # 47 < lethal 100: free
    assert read_ros_yaml(path, lethal_threshold=40).occupancy.tolist() == [[True, True, False]]


def write_rgba(path, pixels) -> None:
    Image.fromarray(np.asarray(pixels, dtype=np.uint8), mode="RGBA").save(path)


RGBA = [
    [
        (0, 0, 0, 0),  # dark, fully transparent
        (150, 150, 150, 0),  # middle band, fully transparent
        (150, 150, 150, 128),  # middle band, half transparent
        (0, 255, 255, 255),  # colour mean 170: p = 0.333, middle band, opaque
        (255, 255, 255, 0),  # white, transparent
    ]
]


def test_scale_mode_alpha(tmp_path):
    write_rgba(tmp_path / "m.png", RGBA)
    write_yaml(tmp_path / "m.yaml", image="m.png", mode="scale")
    ros1 = read_ros_occupancy(tmp_path / "m.yaml")
    # ROS 1: thresholds first, then a fully transparent middle-band pixel is unknown; colour mean w/o alpha
    r = int(99 * ((85 / 255) - 0.196) / (0.65 - 0.196))
    assert ros1.data.tolist() == [[100, -1, 47, r, 0]]
    nav2 = read_ros_occupancy(tmp_path / "m.yaml", flavor="nav2")
    # Nav2: every pixel that is not fully opaque is unknown
    assert nav2.data.tolist() == [[-1, -1, -1, round(100 * ((1 - 170 / 255) - 0.196) / (0.65 - 0.196)), -1]]


def test_trinary_mode_averages_alpha_in(tmp_path):
    write_rgba(tmp_path / "m.png", RGBA)
    write_yaml(tmp_path / "m.yaml", image="m.png")
    occ = read_ros_occupancy(tmp_path / "m.yaml")
    # (R+G+B+A)/4: (0,0,0,0) -> 0 occupied; (150,150,150,0) -> 112.5 unknown; ...,128 -> 144.5 unknown;
    # (0,255,255,255) -> 191.25 -> p = 0.25 unknown; (255,255,255,0) -> 191.25 unknown
    assert occ.data.tolist() == [[100, -1, -1, -1, -1]]


def test_grey_alpha_png_is_three_equal_channels(tmp_path):
    Image.fromarray(np.array([[[254, 255], [254, 0]]], dtype=np.uint8), mode="LA").save(tmp_path / "m.png")
    write_yaml(tmp_path / "m.yaml", image="m.png")
    # (3·254 + 255)/4 = 254.25 -> free; (3·254 + 0)/4 = 190.5 -> p = 0.253 unknown
    assert read_ros_occupancy(tmp_path / "m.yaml").data.tolist() == [[0, -1]]


def test_raw_mode(tmp_path):
    path = ros_pgm(tmp_path, [[0, 50, 100, 101, 200, 255]], mode="raw")
    ros1 = read_ros_occupancy(path)
    assert ros1.data.tolist() == [[0, 50, 100, 101, -56, -1]]  # int8 of the value, as map_server publishes
    assert ros1.occupied.tolist() == [[False, False, True, True, True, False]]  # costmap: u >= 100
    assert ros1.unknown.tolist() == [[False] * 5 + [True]]
    nav2 = read_ros_occupancy(path, flavor="nav2")
    assert nav2.data.tolist() == [[0, 50, 100, -1, -1, -1]]
    neg = read_ros_occupancy(ros_pgm(tmp_path, [[0, 50, 100, 101, 200, 255]], mode="raw", negate=1))
    assert neg.data.tolist() == [[-1, -51, -101, -102, 55, 0]]  # ROS 1 negates before raw: 255 - v


def test_missing_thresholds_use_map_saver_defaults(tmp_path):
    write_pgm(tmp_path / "m.pgm", CUTS)
    (tmp_path / "m.yaml").write_text("image: m.pgm\nresolution: 0.1\n", encoding="utf-8")
    g = read_ros_yaml(tmp_path / "m.yaml")
    assert g.origin == (0.0, 0.0, 0.0) and g.resolution == 0.1
    assert read_ros_occupancy(tmp_path / "m.yaml").data.tolist() == [[100, 100, -1, -1, -1, -1, 0, 0, 0]]


def test_image_path_relative_to_the_yaml_and_absolute(tmp_path, monkeypatch):
    sub = tmp_path / "maps"
    sub.mkdir()
    write_pgm(sub / "m.pgm", CUTS)
    write_yaml(sub / "m.yaml")
    monkeypatch.chdir(tmp_path)  # the image is found next to the YAML, not in the working directory
    assert read_ros_yaml("maps/m.yaml").shape == (1, 9)
    write_yaml(tmp_path / "abs.yaml", image=str(sub / "m.pgm"))
    assert read_ros_yaml(tmp_path / "abs.yaml") == read_ros_yaml(sub / "m.yaml")
    assert bcaco.load_map(tmp_path / "abs.yaml").shape == (1, 9)  # registered with load_map


@pytest.mark.parametrize(
    "keys, message",
    [
        ({"image": None}, "no 'image'"),
        ({"resolution": None}, "no 'resolution'"),
        ({"resolution": -0.1}, "'resolution' must be positive"),
        ({"mode": "fancy"}, "'mode' must be one of"),
        ({"origin": "[1, 2]"}, "'origin' must be three numbers"),
        ({"negate": "maybe"}, "'negate' must be 0 or 1"),
        ({"free_thresh": 0.9}, "free_thresh 0.9 is above occupied_thresh"),
        ({"image": "nothere.pgm"}, "not found"),
    ],
)
def test_bad_yaml(tmp_path, keys, message):
    path = ros_pgm(tmp_path, CUTS, **keys)
    with pytest.raises(InputError, match=re.escape(message)):
        read_ros_yaml(path)


def test_unreadable_image_and_bad_yaml_text(tmp_path):
    (tmp_path / "m.pgm").write_bytes(b"this is not an image")
    write_yaml(tmp_path / "m.yaml")
    with pytest.raises(InputError, match="cannot read"):
        read_ros_yaml(tmp_path / "m.yaml")
    (tmp_path / "bad.yaml").write_text("image: [unclosed\n", encoding="utf-8")
    with pytest.raises(InputError, match="not valid YAML"):
        read_ros_yaml(tmp_path / "bad.yaml")
    (tmp_path / "list.yaml").write_text("- a\n- b\n", encoding="utf-8")
    with pytest.raises(InputError, match="must be a mapping"):
        read_ros_yaml(tmp_path / "list.yaml")
    with pytest.raises(InputError, match="unknown= must be"):
        read_ros_yaml(ros_pgm(tmp_path, CUTS), unknown="maybe")


# -- bundled map and writers ---------------------------------------------------------------------------


def test_bundled_tb3_sandbox():
    g = ros_map("tb3_sandbox")
    assert g.name == "tb3_sandbox" and g.shape == (384, 384)
    assert g.resolution == 0.05 and g.origin == (-10.0, -10.0, 0.0)
    assert g.obstacle_count == 870 + 138683
    assert load_map("ros:tb3_sandbox") == g
    assert load_map("ros:tb3_sandbox", unknown="free").obstacle_count == 870
    p = ros_map_path("tb3_sandbox")
    assert p.exists() and (p.parent / "tb3_sandbox.pgm").exists() and (p.parent / "README.md").exists()
    assert "Apache-2.0" in (p.parent / "README.md").read_text(encoding="utf-8")
    with pytest.raises(InputError, match="unknown bundled ROS map 'nope'; bundled: tb3_sandbox"):
        load_map("ros:nope")


def test_bundled_equals_the_shared_copy():
    shared = read_ros_yaml(shared_data("ros_maps", "tb3_sandbox.yaml"))
    assert np.array_equal(shared.occupancy, ros_map("tb3_sandbox").occupancy)
    assert (
        ros_map_path("tb3_sandbox").read_bytes() == shared_data("ros_maps", "tb3_sandbox.yaml").read_bytes()
    )


def test_write_ros_map_reads_back_identically(tmp_path, rng):
    occ = rng.random((7, 11)) < 0.3
    g = GridMap(occ, resolution=0.15, origin=(-3.3, 12.7, 0.25), name="m")
    image = write_ros_map(g, tmp_path / "out.yaml")
    assert image == tmp_path / "out.pgm"
    back = read_ros_yaml(tmp_path / "out.yaml")
    assert back == g  # occupancy, resolution and origin
    assert read_ros_occupancy(tmp_path / "out.yaml").counts()["unknown"] == 0
    with pytest.raises(InputError, match="no resolution"):
        write_ros_map(GridMap(occ), tmp_path / "x.yaml")


def test_write_txt_round_trip(tmp_path, rng):
    g = GridMap(rng.random((5, 9)) < 0.4)
    write_txt(g, tmp_path / "g.txt")
    assert np.array_equal(load_map(tmp_path / "g.txt").occupancy, g.occupancy)


# -- images -------------------------------------------------------------------------------------------


def test_image_threshold_invert_and_frame(tmp_path):
    Image.fromarray(np.array([[0, 127, 128, 255]], dtype=np.uint8), mode="L").save(tmp_path / "a.png")
    p = tmp_path / "a.png"
    assert read_image(p).occupancy.tolist() == [[True, True, False, False]]  # dark (< 128) = obstacle
    assert read_image(p, invert=True).occupancy.tolist() == [[False, False, True, True]]
    assert read_image(p, threshold=200).occupancy.tolist() == [[True, True, True, False]]
    g = read_image(p, resolution=0.25, origin=(1.0, 2.0))
    assert g.resolution == 0.25 and g.origin == (1.0, 2.0, 0.0)
    assert g.cell_to_world((0, 3)) == pytest.approx((1.875, 2.125))
    with pytest.raises(InputError, match="threshold"):
        read_image(p, threshold=300)
    with pytest.raises(InputError, match="resolution must be positive"):
        read_image(p, resolution=0)


def test_image_formats_colour_and_alpha(tmp_path):
    rgb = np.array([[[255, 0, 0], [0, 0, 255], [200, 200, 200]]], dtype=np.uint8)  # means 85, 85, 200
    for ext in ("png", "bmp", "pgm", "jpg"):
        name = tmp_path / f"c.{ext}"
        img = Image.fromarray(rgb, mode="RGB")
        (img.convert("L") if ext == "pgm" else img).save(name)
        assert bcaco.load_map(name).shape == (1, 3)
    assert read_image(tmp_path / "c.png").occupancy.tolist() == [[True, True, False]]
    rgba = np.array([[[0, 0, 0, 0], [0, 0, 0, 255]]], dtype=np.uint8)  # transparent black = white background
    Image.fromarray(rgba, mode="RGBA").save(tmp_path / "t.png")
    assert read_image(tmp_path / "t.png").occupancy.tolist() == [[False, True]]
    (tmp_path / "bad.png").write_bytes(b"\x89PNG not really")
    with pytest.raises(InputError, match="cannot read"):
        read_image(tmp_path / "bad.png")
    with pytest.raises(InputError, match="not found"):
        read_image(tmp_path / "missing.png")


def test_otsu(tmp_path, rng):
    dark = rng.normal(40, 8, 500)
    light = rng.normal(210, 8, 1500)
    grey = np.clip(np.concatenate([dark, light]), 0, 255)
    t = otsu_threshold(grey)
    assert 60 < t < 190
    # brute-force Otsu: the cut T maximising the between-class variance of {v < T} and {v >= T}
    v = np.rint(grey)
    best = max(range(1, 256), key=lambda T: _between(v, T))
    assert t == best
    assert otsu_threshold(np.full(10, 7.0)) == 128.0  # one level: no split
    img = np.clip(np.rint(grey), 0, 255).astype(np.uint8).reshape(40, 50)
    Image.fromarray(img, mode="L").save(tmp_path / "o.png")
    g = read_image(tmp_path / "o.png", threshold="otsu")
    assert g.obstacle_count == int((v < t).sum())


def _between(v, T):
    a, b = v[v < T], v[v >= T]
    if len(a) == 0 or len(b) == 0:
        return -1.0
    return len(a) * len(b) * (a.mean() - b.mean()) ** 2


# -- world <-> cell ------------------------------------------------------------------------------------


def test_world_cell_round_trips(rng):
    g = ros_map("tb3_sandbox")
    # map_server: origin = lower-left corner of the lower-left pixel; y up
    assert g.cell_to_world((383, 0)) == pytest.approx((-9.975, -9.975))
    assert g.cell_to_world((0, 0)) == pytest.approx((-9.975, 9.175))
    assert g.cell_to_world((0, 383)) == pytest.approx((9.175, 9.175))
    for _ in range(200):
        cell = (int(rng.integers(0, 384)), int(rng.integers(0, 384)))
        assert g.world_to_cell(g.cell_to_world(cell)) == cell
        pt = (float(rng.uniform(0, 384)), float(rng.uniform(0, 384)))
        assert g.world_to_point(g.point_to_world(pt)) == pytest.approx(pt, abs=1e-9)


def test_doctests_of_the_real_map_modules():
    from bcaco.maps import convert, image, map_server, world

    for mod in (world, convert, image, map_server):
        failed, _ = doctest.testmod(mod, optionflags=doctest.ELLIPSIS)
        assert failed == 0, mod.__name__


def test_yaw_is_kept_not_applied():
    g = GridMap([[0]], resolution=1.0, origin=(0.0, 0.0, math.pi / 2))
    assert g.cell_to_world((0, 0)) == (0.5, 0.5)
