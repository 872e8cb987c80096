"""``bcaco validate``: the exact check of a path given as points, on a map.

::

    bcaco validate MAP RESULT.json|POINTS.csv [--collision gppc|touch|strict] [map source options]

The path is our JSON result's ``points`` (a centre-mode result's are its cell centres) or a CSV of
``x,y`` rows in grid units from another planner (a header line optional, blank lines and ``#`` comments
skipped). The rule is ``--collision``, else the JSON's ``collision``, else ``gppc``; ``strict`` checks
centre-mode paths (every point a cell centre). Prints ``valid, length L`` (exit 0) or ``invalid:`` and the
first violation (exit :data:`EXIT_INVALID`); bad input is one ``error:`` line (exit 2). The check is
:func:`bcaco.geometry.validation.validate_points`.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

from ..errors import InputError
from ..geometry.paths import polyline_length
from .common import EXIT_INVALID, EXIT_OK, add_source_options, prepare_from_args

#: Exit code of a path that breaks the rule (SPEC §5).
#: ``--collision`` choices (:data:`bcaco.geometry.validation.VALIDATION_RULES`).
RULES = ("gppc", "touch", "strict")


def add_parser(subparsers) -> None:
    """Register ``bcaco validate`` on ``subparsers``."""
    p = subparsers.add_parser(
        "validate",
        help="check a path given as points (a result JSON or an x,y CSV) exactly against a map",
        description="Check the path in RESULT (our JSON result's points, or a CSV of x,y rows in grid units) "
        "on MAP under a collision rule, exactly; print 'valid, length L' or the first violation.",
        epilog="Exit codes: 0 valid; 4 invalid (the first offending segment or point is printed); "
        "2 bad input; 1 internal error.",
    )
    p.add_argument(
        "map",
        metavar="MAP",
        help="map file as 'bcaco plan' takes it (.txt, .npy, MovingAI .map, ROS .yaml, images) or "
        "literature:NAME / ros:NAME",
    )
    p.add_argument(
        "result",
        metavar="RESULT.json|POINTS.csv",
        help="a 'bcaco plan --json' result (its points), or a CSV of x,y rows (grid units; header optional, "
        "blank lines and # comments skipped)",
    )
    p.add_argument(
        "--collision",
        choices=RULES,
        default=None,
        help="gppc: the GPPC any-angle rule; touch: within the free cells taken as closed squares; strict: "
        "centre-mode paths (every point a cell centre; closed obstacle squares). Default: the JSON's rule, "
        "else gppc",
    )
    add_source_options(p)
    p.set_defaults(func=run)


def read_result(path: str) -> tuple[list[tuple[float, float]], str | None]:
    """``(points, collision)`` of a result file: JSON (by the ``.json`` suffix or a leading ``{``) gives its
    ``points`` and ``collision``, anything else is read as an ``x,y`` CSV (collision ``None``)."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(f"{path}: no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{path}: cannot read it ({exc})") from None
    if p.suffix.lower() == ".json" or text.lstrip().startswith("{"):
        return _read_json(path, text)
    return read_csv_points(path, text), None


def _read_json(path: str, text: str) -> tuple[list[tuple[float, float]], str | None]:
    try:
        d = json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputError(f"{path}: not valid JSON (line {exc.lineno}: {exc.msg})") from None
    if not isinstance(d, dict):
        raise InputError(f"{path}: expected a bcaco result (a JSON object with 'points')")
    collision = d.get("collision")
    if collision is not None and collision not in RULES:
        raise InputError(f"{path}: unknown collision rule {collision!r} (valid: {', '.join(RULES)})")
    if d.get("points") is not None:
        rows, what = d["points"], "points"
    elif d.get("path") is not None:  # a result without points: its cells' centres
        rows, what = [_centre(path, k, cell) for k, cell in enumerate(d["path"])], "path"
    else:
        raise InputError(f"{path}: expected a bcaco result (a JSON object with 'points')")
    if not isinstance(rows, list):
        raise InputError(f"{path}: '{what}' must be a list of [x, y] pairs")
    points = [_pair(path, k, row) for k, row in enumerate(rows)]
    if not points:
        status = d.get("status")
        raise InputError(f"{path}: the result has no path to validate (status {status})")
    return points, collision


def _pair(path: str, k: int, row) -> tuple[float, float]:
    ok = isinstance(row, (list, tuple)) and len(row) == 2
    ok = ok and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in row)
    if not ok or not all(math.isfinite(v) for v in row):
        raise InputError(f"{path}: point {k} must be a pair [x, y] of finite numbers, got {row!r}")
    return float(row[0]), float(row[1])


def _centre(path: str, k: int, cell) -> list[float]:
    ok = isinstance(cell, (list, tuple)) and len(cell) == 2 and all(isinstance(v, int) for v in cell)
    if not ok:
        raise InputError(f"{path}: path cell {k} must be a pair [row, col] of integers, got {cell!r}")
    return [cell[1] + 0.5, cell[0] + 0.5]


def read_csv_points(path: str, text: str) -> list[tuple[float, float]]:
    """The ``x,y`` rows of a CSV text: blank lines and lines starting with ``#`` skipped, a first row that
    has no number taken as the header; any other bad row is an :class:`InputError` naming
    ``path:line``."""
    points: list[tuple[float, float]] = []
    header_seen = False
    for lineno, line in enumerate(text.splitlines(), start=1):
        s = line.strip()
        if not s or s.startswith("#"):
            continue
        fields = [f.strip() for f in s.split(",")]
        values = _numbers(fields)
        if values is None:
            if not points and not header_seen and not any(_is_number(f) for f in fields):
                header_seen = True
                continue
            shown = s if len(s) <= 60 else s[:57] + "..."
            raise InputError(f"{path}:{lineno}: expected a row x,y of two finite numbers, got {shown!r}")
        points.append(values)
    if not points:
        raise InputError(f"{path}: no x,y rows")
    return points


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def _numbers(fields: list[str]) -> tuple[float, float] | None:
    if len(fields) != 2:
        return None
    try:
        x, y = float(fields[0]), float(fields[1])
    except ValueError:
        return None
    return (x, y) if math.isfinite(x) and math.isfinite(y) else None


def run(args: argparse.Namespace) -> int:
    # here: the exact kernels load numba, which `bcaco --help` and the listings must not import
    from ..geometry.validation import validate_points

    points, rule = read_result(args.result)
    collision = args.collision or rule or "gppc"
    grid = prepare_from_args(args, args.map).grid
    violation = validate_points(grid.occupancy, points, collision)
    if violation is not None:
        print(f"invalid: {violation.message()}")
        return EXIT_INVALID
    print(f"valid, length {polyline_length(points):.4f}")
    return EXIT_OK
