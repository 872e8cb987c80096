"""The ``bcaco`` command line (also ``python -m bcaco``).

Commands (one module each in this package; each has ``add_parser(subparsers)`` and ``run(args) -> int``)::

    bcaco plan MAP --start R,C --goal R,C [--planner NAME] [--seed N] ...     (plan.py)
    bcaco planners [--json]                                                   (planners.py)
    bcaco demo [--out DIR] [--seed N]                                         (demo.py)
    bcaco bench SUITE|MAP... [--runs 50] [--db results.sqlite] ...            (bench.py)
    bcaco report results.sqlite [--out DIR]                                   (report.py)
    bcaco smooth-figure [MAP] [--start R,C --goal R,C] [--out PNG] ...        (smooth_figure.py)
    bcaco convert SOURCE [--cell-size M | --cells N] ... --out MAP.txt|.yaml  (convert.py)
    bcaco ros-node [--costmap] [--ros-args -p NAME:=VALUE ...]                (ros_node.py)
    bcaco map-publisher MAP.yaml [--topic map] [--frame map] [--ros-args ...]  (map_publisher.py)
    bcaco validate MAP RESULT.json|POINTS.csv [--collision gppc|touch|strict] (validate.py)

What they share (argument types, ``--param`` parsing, the output-path check, formatting) is in
:mod:`.common`. Library packages never import this package.

Only the subcommand being run is imported (``bcaco planners`` does not load the benchmark machinery,
``bcaco plan`` not the report's): :data:`COMMANDS` names the modules, :func:`command` imports one, and
:func:`build_parser` registers all of them only for ``bcaco --help`` or a name that is no command.

Exit codes (SPEC §5): 0 a path was found; 2 bad input (one line on stderr starting ``error:``);
3 no path exists (start and goal are not connected; the JSON is still written); 4 ``bcaco validate``
found the path invalid (it prints the first violation); 1 anything else,
including a stochastic planner that found no path in this run (``status`` ``failed``); 130 interrupted
(``bcaco plan`` first writes its outputs with the best path found so far).
Set ``BCACO_DEBUG=1`` to get a traceback for internal errors.
"""

from __future__ import annotations

import argparse
import importlib
import os
import signal
import sys
import threading
import traceback
from collections.abc import Sequence
from types import ModuleType

from .._version import __version__
from ..errors import InputError
from ..planners.termination import StopFlag
from .common import (
    EXIT_FAILED,
    EXIT_INPUT,
    EXIT_INTERRUPTED,
    EXIT_NO_PATH,
    EXIT_OK,
    Parser,
    UsageError,
    error_line,
    one_line,
)

__all__ = ["EXIT_FAILED", "EXIT_INPUT", "EXIT_INTERRUPTED", "EXIT_NO_PATH", "EXIT_OK", "build_parser", "main"]

#: Subcommand -> its module in this package, in the order ``bcaco --help`` lists them.
COMMANDS = {
    "plan": "plan",
    "planners": "planners",
    "demo": "demo",
    "bench": "bench",
    "report": "report",
    "smooth-figure": "smooth_figure",
    "convert": "convert",
    "ros-node": "ros_node",
    "map-publisher": "map_publisher",
    "validate": "validate",
}


def command(name: str) -> ModuleType:
    """The module of subcommand ``name`` (imported now: each one loads only what it needs)."""
    return importlib.import_module(f".{COMMANDS[name]}", __name__)


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The ``bcaco`` parser with every subcommand, or with subcommand ``only`` alone (what :func:`main`
    builds for a command line that names it)."""
    parser = Parser(
        prog="bcaco",
        description="Grid path planning with bi-directional collaborative ant colony optimisation (BC-ACO).",
        epilog="Exit codes: 0 path found (validate: path valid), 1 other failure, 2 bad input, 3 no path "
        "exists, 4 validate found the path invalid, 5 stopped (time limit or callback) before a path was "
        "found, 130 interrupted (Ctrl-C; outputs written with the best path so far).",
    )
    parser.add_argument("--version", action="version", version=f"bcaco {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name in [only] if only is not None else COMMANDS:
        command(name).add_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code (the console script passes it to ``sys.exit``)."""
    argv_given = argv
    argv = list(sys.argv[1:] if argv is None else argv)
    interrupt = StopFlag()  # set by Ctrl-C in `bcaco plan`, read by the run's termination condition
    if argv[:1] == ["plan"] and argv_given is None and threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, _sigint_handler(interrupt))
    try:
        if argv[:1] == ["ros-node"]:  # everything after it is the node's (ROS's own --ros-args syntax)
            return int(command("ros-node").run_node(argv[1:]))
        if argv[:1] == ["map-publisher"]:  # likewise (a ROS program)
            return int(command("map-publisher").run_map_publisher(argv[1:]))
        parser = build_parser(argv[0] if argv and argv[0] in COMMANDS else None)
        try:
            args = parser.parse_args(argv)
        except SystemExit as exc:  # --help / --version
            return int(exc.code or 0) if not isinstance(exc.code, str) else EXIT_INPUT
        args.stop_flag = interrupt
        code = int(args.func(args))
        if interrupt.is_set() and code != EXIT_INTERRUPTED:  # a Ctrl-C after the run: its outputs are written
            print("error: interrupted", file=sys.stderr)
            code = EXIT_INTERRUPTED
        if argv_given is None and args.command == "plan":  # the real command, its outputs all written
            _exit_now(code)  # (see _exit_now: a cold `bcaco plan` would wait for numba's teardown)
        return code
    except UsageError as exc:
        print(f"error: {one_line(exc)}", file=sys.stderr)
        return EXIT_INPUT
    except InputError as exc:
        print(f"error: {error_line(exc)}", file=sys.stderr)
        return EXIT_INPUT
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        if argv_given is None:  # the real command (not a test calling main): exit now, see _exit_now
            _exit_now(EXIT_INTERRUPTED)
        return EXIT_INTERRUPTED
    except BrokenPipeError:  # e.g. `bcaco planners | head`
        try:
            sys.stdout = open(os.devnull, "w")  # noqa: SIM115  (silence the flush at exit)
        except OSError:
            pass
        return EXIT_FAILED
    except Exception as exc:  # noqa: BLE001  (the CLI's last line of defence)
        if interrupt.is_set():  # the Ctrl-C surfaced as another error (see _sigint_handler)
            print("error: interrupted", file=sys.stderr)
            if argv_given is None:
                _exit_now(EXIT_INTERRUPTED)
            return EXIT_INTERRUPTED
        if os.environ.get("BCACO_DEBUG") == "1":
            traceback.print_exc()
        detail = one_line(f"{type(exc).__name__}: {exc}")
        print(f"error: internal error: {detail} (set BCACO_DEBUG=1 for a traceback)", file=sys.stderr)
        return EXIT_FAILED


def _sigint_handler(interrupt: StopFlag):
    """The SIGINT handler of ``bcaco plan``: set ``interrupt`` (the run's :class:`StopFlag`: the planner
    stops at its next poll, within milliseconds, and ``bcaco plan`` writes its outputs with the best path
    so far) and raise KeyboardInterrupt as Python does (prompt where no run is going on, e.g. while the
    map loads). Where the raise is lost (inside a ctypes callback while numba compiles) the flag still
    stops the run, and where it surfaces as another error (inside a numba dispatcher call: a SystemError)
    :func:`main` still reports the interrupt."""

    def on_sigint(signum, frame) -> None:
        interrupt.set()
        raise KeyboardInterrupt

    return on_sigint


def _exit_now(code: int) -> None:
    """Flush and end the process at once: after a Ctrl-C, with every ``finally`` block and context manager
    already run by the unwinding, the interpreter's own teardown (numba's and LLVM's objects) would take
    a noticeable fraction of a second more before the shell sees the exit. Likewise at the end of
    ``bcaco plan``, whose every output file is written and closed by then (the teardown is a sizeable share
    of a short cold run)."""
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):
            pass
    os._exit(code)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
