"""Fill numba's kernel cache before the test suite runs in parallel, in two processes at once.

    python -m tests.prewarm

``make test`` runs this first, then ``pytest -n 2``: from a cold cache, the two pytest workers would
otherwise both compile the kernels the first tests of each need — often the same ones, BC-ACO's walks
above all (about two minutes on this 2-core machine), one core's work thrown away. Here BC-ACO's
centre-mode kernels compile in a child process while this one compiles every other planner's, both
vertex modes; a warm cache makes this a few seconds of loading.
"""

from __future__ import annotations

import subprocess
import sys
import time

#: The planners whose centre-mode kernels compile in the child (the longest compilation by far).
CHILD = ("bc-aco",)


def warm(names, centres: bool = True, corners: bool = True) -> None:
    """Compile (or load) the kernels of the planners ``names``: centre mode, and corner mode where the
    planner has one."""
    from bcaco.planners.base import get_planner

    for name in names:
        cls = get_planner(name)
        if centres:
            cls.warmup()
        if corners and cls.corners:
            cls.warmup_corners()


def main(argv: list[str]) -> int:
    if argv[:1] == ["--child"]:
        warm(argv[1:], corners=False)
        return 0
    from bcaco.planners.base import PLANNERS

    t0 = time.perf_counter()
    child = subprocess.Popen([sys.executable, "-m", "tests.prewarm", "--child", *CHILD])
    warm([name for name in PLANNERS if name not in CHILD])
    warm(CHILD, centres=False)
    code = child.wait()
    print(f"prewarm: numba's cache holds every planner's kernels ({time.perf_counter() - t0:.0f} s)")
    return code


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
