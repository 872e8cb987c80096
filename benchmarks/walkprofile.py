"""Where BC-ACO's walk kernel spends its time, by region of its machine code.

    .venv/bin/python benchmarks/walkprofile.py [--map g20_classic] [--seconds 12] [--out DIR]

Default bc-aco runs on a literature map for ``--seconds`` under Linux ``perf record -e cpu-clock`` (the
``linux-perf`` package; a VM without hardware counters still has this software clock). numba compiles
the kernels afresh into a temporary cache (code loaded from the cache is not known to the process's
LLVM), the child dumps the machine code of ``bcaco_walk``'s kernels, and the samples are counted per
kernel and per 128-byte block of the hottest one. ``DIR`` receives that kernel's disassembly (``objdump``)
with each instruction's sample count in the first column: read the hot blocks there (a sample lands on
the instruction after the one waiting, as a rule). The README's breakdown of a g20_classic run comes from
this script.
"""

from __future__ import annotations

import argparse
import collections
import ctypes
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

QUERIES = {"g20_classic": ((0, 0), (19, 19)), "g30_pso": ((29, 0), (0, 29))}


def child(name: str, seconds: float, out: Path) -> None:
    """Plan on ``name`` for ``seconds`` after dumping the kernels' code to ``out`` (``kernels.json``)."""
    import bcaco
    from bcaco.planners import bcaco_walk

    grid = bcaco.maps.literature(name)
    start, goal = QUERIES[name]
    bcaco.plan(grid, start, goal, planner="bc-aco", seed=0)
    mapped = []
    for line in Path("/proc/self/maps").read_text().splitlines():
        lo, hi = (int(v, 16) for v in line.split()[0].split("-"))
        mapped.append((lo, hi))
    symbols = {}
    for cres in bcaco_walk._iterations.overloads.values():
        for fn in cres.library._final_module.functions:
            if not fn.is_declaration and ("bcaco_walk" in fn.name or "bcaco_scan" in fn.name):
                address = cres.library.get_pointer_to_function(fn.name)
                if address:
                    symbols[fn.name] = address
    if not symbols:
        raise SystemExit("walkprofile: the kernels came from numba's cache (want an empty NUMBA_CACHE_DIR)")
    ordered = sorted(symbols.items(), key=lambda kv: kv[1])
    kernels = []
    for k, (fname, lo) in enumerate(ordered):
        hi = ordered[k + 1][1] if k + 1 < len(ordered) else lo + 2**16
        hi = min([hi, lo + 2**19] + [b for a, b in mapped if a <= lo < b])  # never past its mapping
        path = out / f"kernel{k}.bin"
        path.write_bytes(ctypes.string_at(lo, hi - lo))
        kernels.append({"name": fname, "lo": lo, "hi": hi, "file": str(path)})
    (out / "kernels.json").write_text(json.dumps(kernels))
    t0, runs = time.perf_counter(), 0
    while time.perf_counter() - t0 < seconds:
        bcaco.plan(grid, start, goal, planner="bc-aco", seed=runs)
        runs += 1
    print(f"{runs} runs of bc-aco on {name} in {seconds:.0f} s", flush=True)


def short(symbol: str) -> str:
    """``_population`` from numba's mangled ``_ZN5bcaco8planners10bcaco_walk11_populationB3v46...``."""
    found = re.search(r"bcaco_(?:walk|scan)\d+(_?[A-Za-z_]+?)B\d", symbol)
    return (found.group(1) if found else symbol[:40]) + (" (wrapper)" if "cpython" in symbol else "")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--map", default="g20_classic", choices=sorted(QUERIES))
    ap.add_argument("--seconds", type=float, default=12.0)
    ap.add_argument("--out", default=None, help="directory for the annotated disassembly (default: temp)")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    out = Path(args.out or tempfile.mkdtemp(prefix="walkprofile-"))
    out.mkdir(parents=True, exist_ok=True)
    if args.child:
        child(args.map, args.seconds, out)
        return 0
    missing = [tool for tool in ("perf", "objdump") if shutil.which(tool) is None]
    if missing:
        print(f"walkprofile: needs {' and '.join(missing)} (Debian: linux-perf, binutils)", file=sys.stderr)
        return 2
    data = out / "perf.data"
    with tempfile.TemporaryDirectory(prefix="walkprofile-numba-") as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        cmd = [sys.executable, __file__, "--child", "--map", args.map, "--seconds", str(args.seconds)]
        record = ["perf", "record", "-q", "-e", "cpu-clock", "-F", "10000", "-o", str(data), "--", *cmd]
        print(f"compiling the kernels afresh, then sampling for {args.seconds:.0f} s ...", flush=True)
        if subprocess.run(record + ["--out", str(out)], env=env).returncode != 0:
            print("walkprofile: perf record failed (perf_event_paranoid?)", file=sys.stderr)
            return 1
    kernels = json.loads((out / "kernels.json").read_text())
    ips = subprocess.run(
        ["perf", "script", "-i", str(data), "-F", "ip"], capture_output=True, text=True, check=True
    ).stdout.split()
    per_kernel: collections.Counter = collections.Counter()
    per_ip: collections.Counter = collections.Counter()
    for ip in map(lambda v: int(v, 16), ips):
        for k, kern in enumerate(kernels):
            if kern["lo"] <= ip < kern["hi"]:
                per_kernel[k] += 1
                per_ip[(k, ip - kern["lo"])] += 1
                break
    if not per_kernel:
        print("walkprofile: no samples in the kernels", file=sys.stderr)
        return 1
    total = sum(per_kernel.values())
    print(f"{total} samples in the walk kernels ({len(ips)} in the process, compilation included)")
    for k, n in per_kernel.most_common():
        print(f"  {short(kernels[k]['name']):<28} {100 * n / total:5.1f} %")
    hot = per_kernel.most_common(1)[0][0]
    listing = subprocess.run(
        ["objdump", "-D", "-b", "binary", "-mi386:x86-64", kernels[hot]["file"]],
        capture_output=True, text=True, check=True,
    ).stdout.splitlines()  # fmt: skip
    annotated = []
    for line in listing:
        m = re.match(r"\s+([0-9a-f]+):\s", line)
        annotated.append(f"{per_ip.get((hot, int(m.group(1), 16)), 0) if m else 0:7d} {line}")
    target = out / f"{short(kernels[hot]['name']).strip()}.s"
    target.write_text("\n".join(annotated) + "\n")
    blocks: collections.Counter = collections.Counter()
    for (k, offset), n in per_ip.items():
        if k == hot:
            blocks[offset // 128 * 128] += n
    n_hot = per_kernel[hot]
    print(f"hottest 128-byte blocks of {short(kernels[hot]['name'])} (offsets into {target}):")
    for offset, n in blocks.most_common(16):
        print(f"  {offset:#07x}  {100 * n / n_hot:5.1f} %")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
