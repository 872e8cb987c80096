"""Map readers: text grids, ``.npy`` arrays, MovingAI ``.map`` and ``.scen`` files.

The map readers register their extensions (``.txt``, ``.npy``, ``.map``) with :mod:`.registry`, so that
``load_map(path)`` finds them. Every reader raises :class:`~bcaco.errors.InputError` with the file and
line where the input is wrong.
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..files import check_input_file
from .grid import Cell, GridMap
from .registry import register_reader

#: Text grid symbols: value 1 = obstacle, 0 = free.
TEXT_SYMBOLS = {"0": False, "1": True, ".": False, "#": True, "@": True}
#: MovingAI terrain: '.', 'G', 'S' passable; '@', 'O', 'T', 'W' blocked (water is not passable from terrain).
MOVINGAI_SYMBOLS = {".": False, "G": False, "S": False, "@": True, "O": True, "T": True, "W": True}


def _read_text(path: Path, what: str = "map") -> str:
    check_input_file(path, f"{what} file")
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise InputError(f"{what} file not found: {path}") from None
    except IsADirectoryError:
        raise InputError(f"{what} path is a directory, not a file: {path}") from None
    except OSError as exc:
        raise InputError(f"cannot read {what} file {path}: {exc.strerror or exc}") from None
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise InputError(f"{path}: not a text file (not valid UTF-8)") from None


def parse_text_grid(text: str, source: str = "<text>") -> np.ndarray:
    """Parse rows of ``0``/``1`` (spaces, tabs or commas optional; ``#``/``@`` obstacle, ``.`` free).

    Blank lines and lines starting with ``%`` or ``;`` (comments) are skipped.

    >>> parse_text_grid("0 1\\n..").astype(int).tolist()
    [[0, 1], [0, 0]]
    """
    rows: list[list[bool]] = []
    width = None
    first_line = 0
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line or line[0] in "%;":
            continue
        tokens = line.replace(",", " ").replace("\t", " ")
        cells = [ch for ch in tokens if ch != " "]
        row = []
        for col, ch in enumerate(cells):
            if ch not in TEXT_SYMBOLS:
                raise InputError(
                    f"{source}, line {lineno}: character {ch!r} (column {col + 1}) is not a map symbol "
                    f"(use 0/1, '.' free, '#' or '@' obstacle)"
                )
            row.append(TEXT_SYMBOLS[ch])
        if width is None:
            width, first_line = len(row), lineno
        elif len(row) != width:
            raise InputError(
                f"{source}, line {lineno}: row has {len(row)} cells but line {first_line} has {width} "
                f"(ragged rows)"
            )
        rows.append(row)
    if not rows:
        raise InputError(f"{source}: the map is empty (no rows)")
    return np.array(rows, dtype=bool)


def read_txt(path: str | os.PathLike) -> GridMap:
    """A text grid: one row per line, ``0``/``1`` with or without spaces (``#``/``@``/``.`` accepted)."""
    p = Path(path)
    occ = parse_text_grid(_read_text(p), str(p))
    return GridMap(occ, name=p.stem)


def read_npy(path: str | os.PathLike) -> GridMap:
    """A 2-D ``.npy`` array; any non-zero value is an obstacle."""
    p = Path(path)
    if not p.exists():
        raise InputError(f"map file not found: {p}")
    check_input_file(p, "map file")
    try:
        arr = np.load(p, allow_pickle=False)
    except (ValueError, OSError):  # numpy's message would suggest allow_pickle: never load pickles here
        raise InputError(f"{p}: not a NumPy .npy array of numbers (damaged, or it holds objects)") from None
    if arr.ndim != 2:
        raise InputError(f"{p}: a map array must be 2-D, got shape {arr.shape}")
    if arr.size == 0:
        raise InputError(f"{p}: the map is empty")
    if not (np.issubdtype(arr.dtype, np.number) or arr.dtype == bool):
        raise InputError(f"{p}: array dtype {arr.dtype} is not numeric or boolean")
    if np.issubdtype(arr.dtype, np.floating) and not np.all(np.isfinite(arr)):
        raise InputError(f"{p}: array contains NaN or infinite values")
    return GridMap(arr != 0, name=p.stem)


def parse_movingai_map(text: str, source: str = "<map>") -> np.ndarray:
    """Parse a MovingAI ``.map`` (``type octile / height H / width W / map`` then H rows of W)."""
    lines = text.splitlines()
    header: dict[str, str] = {}
    i = 0
    while i < len(lines):
        line = lines[i].strip()
        i += 1
        if not line:
            continue
        if line.lower() == "map":
            break
        parts = line.split(None, 1)
        if len(parts) != 2 or parts[0].lower() not in ("type", "height", "width"):
            raise InputError(f"{source}, line {i}: expected 'type', 'height', 'width' or 'map', got {line!r}")
        header[parts[0].lower()] = parts[1].strip()
    else:
        raise InputError(f"{source}: no 'map' line (not a MovingAI .map file)")
    for key in ("height", "width"):
        if key not in header:
            raise InputError(f"{source}: header has no '{key}' line")
        if not header[key].isdigit() or int(header[key]) <= 0:
            raise InputError(f"{source}: header '{key}' must be a positive integer, got {header[key]!r}")
    h, w = int(header["height"]), int(header["width"])
    rest = sum(len(line) for line in lines[i:])  # the grid's characters: at least one per declared cell
    if h * w > rest:
        rows = sum(1 for line in lines[i:] if line.strip())
        found = f"{rows} row{'s' if rows != 1 else ''}, {rest} characters"
        raise InputError(
            f"{source}: header says height {h} and width {w} ({h * w} cells), but the grid has only {found} "
            f"(damaged header or truncated file)"
        )
    occ = np.zeros((h, w), dtype=bool)
    lut = np.full(256, 2, dtype=np.uint8)  # 2 = invalid
    for ch, blocked in MOVINGAI_SYMBOLS.items():
        lut[ord(ch)] = 1 if blocked else 0
    r = 0
    while r < h:
        if i >= len(lines):
            raise InputError(f"{source}: header says height {h} but the grid has only {r} rows")
        raw = lines[i].rstrip("\r\n")
        i += 1
        if len(raw) != w:
            raise InputError(f"{source}, line {i}: row has {len(raw)} cells, header says width {w}")
        try:
            codes = lut[np.frombuffer(raw.encode("ascii"), dtype=np.uint8)]
        except UnicodeEncodeError:
            codes = np.array([2], dtype=np.uint8)
        if np.any(codes == 2):
            bad = next(ch for ch in raw if ch not in MOVINGAI_SYMBOLS)
            raise InputError(
                f"{source}, line {i}: character {bad!r} is not a MovingAI terrain symbol (. G S @ O T W)"
            )
        occ[r] = codes == 1
        r += 1
    if any(line.strip() for line in lines[i:]):
        raise InputError(f"{source}, line {i + 1}: more rows than the header's height {h}")
    return occ


def read_movingai_map(path: str | os.PathLike) -> GridMap:
    """A MovingAI benchmark ``.map`` file."""
    p = Path(path)
    return GridMap(parse_movingai_map(_read_text(p), str(p)), name=p.stem)


@dataclass(frozen=True)
class ScenarioQuery:
    """One line of a MovingAI ``.scen`` file, with cells converted to ``(row, col)``."""

    bucket: int
    map_name: str
    width: int
    height: int
    start: Cell
    goal: Cell
    optimal_length: float


#: The ``.scen`` format versions :func:`read_scen` reads (MovingAI's current one).
SCEN_VERSIONS = ("1", "1.0")


def read_scen(path: str | os.PathLike, grid: GridMap | None = None) -> list[ScenarioQuery]:
    """Read a MovingAI ``.scen`` (``version 1``; fields bucket, map, w, h, sx, sy, gx, gy, optimum).

    The optimum is the 8-neighbour octile length without corner cutting (``collision="strict"``).
    Scenario x is the column and y the row: the returned cells are ``(row, col) = (y, x)``.

    The first line must be ``version 1`` (another version, or none, is an :class:`InputError`: its fields
    could mean something else). Every query's cells must lie inside the size its line declares, and inside
    ``grid`` when the map is given.
    """
    p = Path(path)
    text = _read_text(p, "scenario")
    lines = text.splitlines()
    first = next(((k, ln.strip()) for k, ln in enumerate(lines, start=1) if ln.strip()), None)
    if first is None:
        raise InputError(f"{p}: empty scenario file (expected a 'version 1' line, then queries)")
    words = first[1].split()
    if words[0].lower() != "version":
        raise InputError(f"{p}, line {first[0]}: no 'version 1' line first (not a MovingAI .scen file?)")
    if len(words) != 2 or words[1] not in SCEN_VERSIONS:
        raise InputError(
            f"{p}, line {first[0]}: scenario format {first[1]!r} is not supported (only 'version 1')"
        )
    out: list[ScenarioQuery] = []
    for lineno, raw in enumerate(lines, start=1):
        line = raw.strip()
        if not line or lineno == first[0]:
            continue
        f = raw.split("\t") if "\t" in raw else raw.split()
        f = [x.strip() for x in f if x.strip() != ""]
        if len(f) != 9:
            raise InputError(f"{p}, line {lineno}: expected 9 fields, got {len(f)}")
        try:
            bucket, w, h, sx, sy, gx, gy = (int(f[k]) for k in (0, 2, 3, 4, 5, 6, 7))
            opt = float(f[8])
        except ValueError:
            raise InputError(f"{p}, line {lineno}: fields are not numbers: {line!r}") from None
        if not math.isfinite(opt):
            raise InputError(f"{p}, line {lineno}: optimal length is not finite")
        if w <= 0 or h <= 0:
            raise InputError(f"{p}, line {lineno}: map size {w}x{h} (width x height) is not positive")
        for what, (x, y) in (("start", (sx, sy)), ("goal", (gx, gy))):
            if not (0 <= x < w and 0 <= y < h):
                raise InputError(
                    f"{p}, line {lineno}: {what} x={x}, y={y} is outside the {w}x{h} map the line declares "
                    f"(width x height)"
                )
            if grid is not None and not (x < grid.width and y < grid.height):
                named = f" {grid.name}" if grid.name else ""
                raise InputError(
                    f"{p}, line {lineno}: {what} x={x}, y={y} is outside the map{named} of "
                    f"{grid.size_text} cells (width x height)"
                )
        out.append(ScenarioQuery(bucket, f[1], w, h, (sy, sx), (gy, gx), opt))
    return out


def iter_scen(path: str | os.PathLike, grid: GridMap | None = None) -> Iterator[ScenarioQuery]:
    """Iterate over the queries of a ``.scen`` file (see :func:`read_scen`)."""
    yield from read_scen(path, grid)


register_reader(".txt", read_txt)
register_reader(".npy", read_npy)
register_reader(".map", read_movingai_map)
