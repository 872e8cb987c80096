"""Where numba caches bcaco's compiled kernels: a folder keyed by the package's source.

numba's on-disk cache (``cache=True``) is invalidated only when the file that *defines* a function
changes, not when a kernel it calls (and inlines) in another file does: after editing
``planners/aco_core.py``, the cached BC-ACO walk would still run the old code. To rule that out, bcaco
points numba at ``~/.cache/bcaco/numba/<hash of every bcaco source file>`` (``$XDG_CACHE_HOME`` is
honoured), so any change to any source file starts a fresh cache. A ``NUMBA_CACHE_DIR`` set by the user
wins. This module must run before any kernel is decorated, so ``bcaco/__init__.py`` imports it first.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

from numba.core import config


def source_hash(package_dir: Path) -> str:
    h = hashlib.sha1()
    for path in sorted(package_dir.rglob("*.py")):
        h.update(path.relative_to(package_dir).as_posix().encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


def configure() -> str | None:
    """Set numba's cache folder for this process (unless ``NUMBA_CACHE_DIR`` is set); returns it."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return None
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "bcaco" / "numba"
    folder = base / source_hash(Path(__file__).resolve().parent)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:
        return None  # unwritable home: numba falls back to its own locations
    config.CACHE_DIR = str(folder)
    return str(folder)


CACHE_DIR = configure()
