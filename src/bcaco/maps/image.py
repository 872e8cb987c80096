"""Floor-plan images (``.png .pgm .bmp .jpg .jpeg``) as occupancy grids, and the pixel reader they share
with the ROS map_server reader (:mod:`bcaco.maps.map_server`).

A floor plan is thresholded on its grey level: by default a pixel is an **obstacle when its grey value is
below 128** (dark = obstacle, light = free, on the 0–255 scale). ``threshold`` changes the cut,
``threshold="otsu"`` picks it from the image's histogram (Otsu's method), and ``invert=True`` swaps the
meaning (light = obstacle). The grey value of a colour pixel is the mean of its R, G and B values, as
map_server computes it; a pixel with an alpha channel is first composited over white, so a transparent
background is free space. 16-bit images are scaled to 0–255.

An image carries no metric frame; pass ``resolution`` (metres per pixel) and optionally ``origin``
(``(x, y[, yaw])`` of the lower-left corner, ROS convention) to get world coordinates. To read a ROS map
image with map_server's trinary rule (occupied / free / unknown), load its ``.yaml`` instead
(:func:`bcaco.maps.map_server.read_ros_yaml`).
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError, MemoryLimitError
from ..files import check_input_file
from ..geometry.base import DEFAULT_MEMORY_LIMIT
from .grid import GridMap
from .registry import register_reader

#: Extensions read by :func:`read_image` (registered with :func:`bcaco.maps.load_map`).
IMAGE_EXTENSIONS = (".png", ".pgm", ".bmp", ".jpg", ".jpeg")
#: Default grey-level cut: a pixel darker than this (value < 128) is an obstacle.
DEFAULT_THRESHOLD = 128.0


@dataclass(frozen=True, eq=False)
class Pixels:
    """An image's pixels as the map readers need them.

    ``colour`` is float64 ``(H, W, C)`` with ``C`` = 1 (grey) or 3 (R, G, B) on the 0–255 scale (a grey
    image with alpha is given three equal colour channels, as SDL and ImageMagick load it); ``alpha`` is
    float64 ``(H, W)`` (255 = opaque) or None when the image has no alpha channel. Row 0 is the top row.
    """

    colour: np.ndarray
    alpha: np.ndarray | None
    mode: str
    path: Path

    @property
    def shape(self) -> tuple[int, int]:
        h, w = self.colour.shape[:2]
        return h, w


#: Bytes of one decoded pixel per Pillow mode (others: 4).
_MODE_BYTES = {"1": 1, "L": 1, "P": 1, "LA": 2, "La": 2, "PA": 2, "RGB": 3, "YCbCr": 3, "LAB": 3, "HSV": 3,
               "I;16": 2, "I;16B": 2, "I;16L": 2, "I;16N": 2}  # fmt: skip
#: Modes :func:`read_pixels` keeps as they are (others are converted, one more decoded copy).
_KEPT_MODES = ("L", "LA", "RGB", "RGBA", "I", "I;16", "I;16B", "I;16L", "I;16N")
_GREY_MODES = ("1", "L", "I", "F", "I;16", "I;16B", "I;16L", "I;16N")


def pixels_memory_estimate(width: int, height: int, mode: str) -> int:
    """Bytes :func:`read_pixels` and the thresholding after it need for a ``width`` × ``height`` image of
    Pillow ``mode`` (an upper bound, from the header alone): the decoded pixels, a converted copy when
    the mode is converted, the NumPy copy, float64 colour channels (1 grey or 3), alpha and grey level,
    and the obstacle mask."""
    raw = _MODE_BYTES.get(mode, 4)
    converted = 0 if mode in _KEPT_MODES else 4
    channels = 1 if mode in _GREY_MODES else 3
    per_pixel = 2 * raw + converted + 8 * channels + 8 + 8 + 1
    return int(width) * int(height) * per_pixel


def read_pixels(
    path: str | os.PathLike, what: str = "image", memory_limit: int | None = DEFAULT_MEMORY_LIMIT
) -> Pixels:
    """Read an image file with Pillow; :class:`InputError` (naming ``path``) when it is missing or unreadable.

    Palette images are expanded to their colours (map_server under ROS 1 would read palette indices).
    The pixel count is read from the header first (Pillow decodes lazily): an image whose loading would
    need more than ``memory_limit`` bytes (:func:`pixels_memory_estimate`; ``None`` = no limit) raises
    :class:`~bcaco.errors.MemoryLimitError` before any pixel is decoded.
    """
    from PIL import Image, UnidentifiedImageError  # here: Pillow costs cold start; only images need it

    p = Path(path)
    if not p.exists():
        raise InputError(f"{what} file not found: {p}")
    if p.is_dir():
        raise InputError(f"{what} path is a directory, not a file: {p}")
    check_input_file(p, f"{what} file")
    try:
        with Image.open(p) as src:
            _check_pixels(src, p, what, memory_limit)
            src.load()
            img: Image.Image = src
            mode = img.mode
            if mode == "1":
                img = img.convert("L")
            elif mode in ("P", "PA"):
                has_alpha = mode == "PA" or "transparency" in img.info
                img = img.convert("RGBA" if has_alpha else "RGB")
            elif mode in ("RGBa", "La"):
                img = img.convert("RGBA")
            elif mode not in ("L", "LA", "RGB", "RGBA", "I", "I;16", "I;16B", "I;16L", "I;16N"):
                img = img.convert("RGB")  # CMYK, YCbCr, LAB, HSV, F, ...
            arr = np.asarray(img)
            final_mode = img.mode
    except MemoryLimitError:
        raise
    except UnidentifiedImageError:
        raise InputError(
            f"{what} file {p}: cannot read it as an image (not a PNG/PGM/BMP/JPEG file?)"
        ) from None
    except (OSError, ValueError, SyntaxError) as exc:  # truncated or corrupt files
        raise InputError(f"{what} file {p}: cannot read the image ({_one_line(exc)})") from None
    except Image.DecompressionBombError as exc:  # Pillow refuses the header before _check_pixels sees it
        _refuse_bomb(exc, p, what, memory_limit, 2 * (Image.MAX_IMAGE_PIXELS or 0))
    if arr.ndim == 2:
        colour = arr.astype(np.float64)
        if final_mode.startswith("I"):
            colour = colour / 257.0  # 16-bit → 0..255
        colour = colour[:, :, None]
        alpha = None
    elif final_mode == "LA":
        grey = arr[:, :, 0].astype(np.float64)
        colour = np.repeat(grey[:, :, None], 3, axis=2)
        alpha = arr[:, :, 1].astype(np.float64)
    elif final_mode == "RGBA":
        colour = arr[:, :, :3].astype(np.float64)
        alpha = arr[:, :, 3].astype(np.float64)
    else:
        colour = arr[:, :, :3].astype(np.float64)
        alpha = None
    if colour.shape[0] == 0 or colour.shape[1] == 0:
        raise InputError(f"{what} file {p}: the image is empty")
    return Pixels(colour, alpha, mode, p)


def _check_pixels(img, path: Path, what: str, memory_limit: int | None) -> None:
    """Refuse an image whose header declares more pixels than ``memory_limit`` allows (before decoding)."""
    if memory_limit is None:
        return
    w, h = img.size
    est = pixels_memory_estimate(w, h, img.mode)
    if est > memory_limit:
        raise MemoryLimitError(
            f"{what} file {path} ({w}x{h} px, width x height)", est, memory_limit,
            "raise memory_limit=, or scale the image down",
        )  # fmt: skip


def _refuse_bomb(exc: BaseException, path: Path, what: str, memory_limit: int | None, least: int) -> None:
    """Answer Pillow's decompression-bomb refusal (an image of more than ``least`` pixels, the count in its
    message) with the memory limit's own error where the limit is what the image exceeds."""
    found = re.search(r"\((\d+) pixels\)", str(exc))
    pixels = int(found.group(1)) if found else least
    est = pixels_memory_estimate(pixels, 1, "L")  # the least any mode needs
    if memory_limit is not None and est > memory_limit:
        raise MemoryLimitError(
            f"{what} file {path} ({pixels} px)",
            est,
            memory_limit,
            "raise memory_limit=, or scale the image down",
        ) from None
    raise InputError(
        f"{what} file {path}: {pixels} pixels, more than Pillow decodes safely ({_one_line(exc)})"
    ) from None


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__


def grey_levels(pixels: Pixels) -> np.ndarray:
    """Grey level 0–255 of each pixel: mean of the colour channels, composited over white by alpha."""
    grey = pixels.colour.mean(axis=2)
    if pixels.alpha is not None:
        a = pixels.alpha / 255.0
        grey = a * grey + (1.0 - a) * 255.0
    return grey


def otsu_threshold(grey: np.ndarray) -> float:
    """Otsu's threshold of grey levels 0–255, as a cut ``T``: obstacle iff ``value < T`` (dark class).

    The histogram is of the levels rounded to integers; ``T`` maximises the between-class variance of
    ``{v < T}`` and ``{v >= T}`` (the lowest such ``T`` on ties). An image with a single grey level has no
    split; then :data:`DEFAULT_THRESHOLD` is returned.

    >>> otsu_threshold(np.array([[10, 10, 200, 200]]))
    11.0
    """
    levels = np.clip(np.rint(np.asarray(grey, dtype=np.float64)), 0, 255).astype(np.int64).ravel()
    hist = np.bincount(levels, minlength=256).astype(np.float64)
    total = hist.sum()
    if total == 0 or np.count_nonzero(hist) < 2:
        return DEFAULT_THRESHOLD
    v = np.arange(256, dtype=np.float64)
    w0 = np.cumsum(hist)[:-1]  # pixels with value <= t, i.e. < T = t + 1
    m0 = np.cumsum(hist * v)[:-1]
    w1 = total - w0
    mt = float((hist * v).sum())
    with np.errstate(divide="ignore", invalid="ignore"):
        between = w0 * w1 * (m0 / w0 - (mt - m0) / w1) ** 2
    between = np.where((w0 > 0) & (w1 > 0), between, -1.0)
    t = int(np.argmax(between))
    return float(t + 1)


def _check_threshold(threshold) -> float | str:
    if isinstance(threshold, str):
        if threshold.strip().lower() == "otsu":
            return "otsu"
        try:
            threshold = float(threshold)
        except ValueError:
            raise InputError(f"threshold must be a grey level 0..256 or 'otsu', got {threshold!r}") from None
    if isinstance(threshold, bool) or not isinstance(threshold, (int, float, np.integer, np.floating)):
        raise InputError(f"threshold must be a grey level 0..256 or 'otsu', got {threshold!r}")
    t = float(threshold)
    if not (math.isfinite(t) and 0.0 <= t <= 256.0):
        raise InputError(f"threshold must be a grey level between 0 and 256 (or 'otsu'), got {threshold!r}")
    return t


def image_occupancy(
    pixels: Pixels, threshold: float | str = DEFAULT_THRESHOLD, invert: bool = False
) -> tuple[np.ndarray, float]:
    """``(obstacle mask, threshold used)``: obstacle iff grey ``< threshold`` (``>=`` with ``invert``)."""
    t = _check_threshold(threshold)
    grey = grey_levels(pixels)
    if t == "otsu":
        t = otsu_threshold(grey)
    dark = grey < t
    return (~dark if invert else dark), float(t)


def read_image(
    path: str | os.PathLike,
    threshold: float | str = DEFAULT_THRESHOLD,
    invert: bool = False,
    resolution: float | None = None,
    origin: tuple[float, ...] | None = None,
    memory_limit: int | None = DEFAULT_MEMORY_LIMIT,
) -> GridMap:
    """A floor-plan image as a :class:`GridMap`, one cell per pixel (row 0 = the image's top row).

    A pixel is an obstacle when its grey level (0–255) is below ``threshold`` (default 128: dark =
    obstacle); ``threshold="otsu"`` chooses the cut by Otsu's method; ``invert=True`` makes light pixels
    the obstacles. ``resolution`` (m/pixel) and ``origin`` (world pose of the lower-left corner) give the
    map a metric frame. An image too large for ``memory_limit`` bytes is refused from its header
    (:func:`read_pixels`).
    """
    if resolution is not None:
        try:
            resolution = float(resolution)
        except (TypeError, ValueError):
            raise InputError(f"{path}: resolution must be a number of metres per pixel") from None
        if not (math.isfinite(resolution) and resolution > 0):
            raise InputError(f"{path}: resolution must be positive, got {resolution:g} m/pixel")
    elif origin is not None:
        raise InputError(f"{path}: an origin needs a resolution (metres per pixel)")
    occ, _t = image_occupancy(read_pixels(path, memory_limit=memory_limit), threshold, invert)
    return GridMap(occ, resolution=resolution, origin=origin, name=Path(path).stem)


for _ext in IMAGE_EXTENSIONS:
    register_reader(_ext, read_image)
