"""``bcaco planners``: every registered planner with its parameters, defaults and ranges (or JSON)."""

from __future__ import annotations

import argparse

from ..planners.base import PLANNERS
from ..results import dumps, jsonable
from .common import EXIT_OK


def add_parser(subparsers) -> None:
    """Register ``bcaco planners`` on ``subparsers``."""
    p = subparsers.add_parser(
        "planners",
        help="list planners and their parameters",
        description="List every registered planner with its parameters, defaults and ranges.",
    )
    p.add_argument("--json", action="store_true", help="print a machine-readable JSON list")
    p.set_defaults(func=run)


def planners_info() -> list[dict]:
    """Every registered planner as a JSON-ready dict (name, moves, stochastic, summary, parameters)."""
    out = []
    for name, cls in PLANNERS.items():
        out.append(
            {
                "name": name,
                "moves": cls.moves,
                "stochastic": bool(cls.stochastic),
                "summary": cls.summary,
                "params": [jsonable(s.as_dict()) for s in cls.Params.specs()],
            }
        )
    return out


def format_planners(info: list[dict]) -> str:
    if not info:
        return "no planners registered"
    blocks = []
    for p in info:
        kind = "stochastic" if p["stochastic"] else "deterministic"
        lines = [f"{p['name']}  ({p['moves']}, {kind})"]
        if p["summary"]:
            lines.append(f"    {p['summary']}")
        if p["params"]:
            rows = [
                (s["name"], s["type"], _fmt_default(s["default"]), s["range"], s["help"]) for s in p["params"]
            ]
            widths = [max(len(r[i]) for r in rows) for i in range(4)]
            lines.append("    parameters:")
            for r in rows:
                cols = [r[i].ljust(widths[i]) for i in range(4)]
                lines.append(f"      {cols[0]}  {cols[1]}  default {cols[2]}  {cols[3]}  {r[4]}".rstrip())
        else:
            lines.append("    parameters: none")
        blocks.append("\n".join(lines))
    return "\n\n".join(blocks)


def _fmt_default(v) -> str:
    if v is None:
        return "none"
    if isinstance(v, bool):
        return "true" if v else "false"
    return str(v)


def run(args: argparse.Namespace) -> int:
    """``bcaco planners``: returns the exit code (0)."""
    info = planners_info()
    if args.json:
        print(dumps(info))
    else:
        print(format_planners(info))
    return EXIT_OK
