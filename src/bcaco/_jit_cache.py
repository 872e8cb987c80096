"""Where numba caches bcaco's compiled kernels, and what numba's first load may skip.

**Cache folder.** numba's on-disk cache (``cache=True``) is invalidated only when the file that *defines* a
function changes, not when a kernel it calls (and inlines) in another file does: after editing
``planners/aco_core.py``, the cached BC-ACO walk would still run the old code. So bcaco points numba at
``~/.cache/bcaco/numba/<hash of every bcaco source file>-py<X.Y>-numba<version>`` (``$XDG_CACHE_HOME`` is
honoured): any change to any source file starts a fresh cache. numba itself names the cache of a file
after the file's *absolute* folder, so every clone or install location would compile everything again;
bcaco's files are instead cached under their path *inside the package* (:class:`PackageCacheLocator`),
so two clones of the same source share one cache. A ``NUMBA_CACHE_DIR`` set by the user wins (and numba's
own naming applies).

**First load.** When numba's CPU target first initialises (the first kernel call, compiled or cached), its
``numba.np.arraymath`` module probes for a BLAS by importing ``scipy.linalg.cython_blas``, which imports
all of ``scipy.linalg`` — about 0.3 s, for kernels that never call BLAS. :func:`defer_blas_probe` lets that
one probe succeed without the import (numba re-imports the real module, via ``ensure_blas``, whenever a
kernel really uses ``np.dot`` or ``np.linalg``, so nothing else changes); ``BCACO_NUMBA_BLAS_PROBE=1``
keeps numba's own behaviour. Threaded kernels use passive OpenMP waiting (``OMP_WAIT_POLICY=PASSIVE``
unless set), so idle workers do not spin.

Loading bcaco's own kernels from the cache skips what loading compiled code does not need (numba's target
refresh, compiling its runtime's module, importing numba modules for their globals, parsing the linking
bitcode): :func:`bcaco._jit_load.defer_first_load`, installed by :func:`configure`'s caller
(``BCACO_NUMBA_FULL_LOAD=1`` keeps numba's own behaviour).

**Import.** This module does not import numba: ``import bcaco``, ``bcaco planners`` and ``bcaco --help``
never load it (nor ``importlib.abc``: the finders and loaders here are plain classes, as the import system
only calls their methods). It sets ``OMP_WAIT_POLICY``, defers the BLAS probe and installs a finder that runs
:func:`configure` the moment numba itself is first imported (:class:`_ConfigureOnImport`), so the cache
folder and locator are in place before any of bcaco's kernel modules decorates a kernel, whichever of
them is imported first (or at once, when numba was imported before bcaco). :func:`current_cache_dir`
gives the folder, importing numba if needed.

**Cold cache.** A planner's first run in a fresh cache compiles its kernels (seconds). :func:`is_warm`
tells whether that is still to come: after a planner's ``warmup`` the command line records which of
numba's index files (``*.nbi``) the cache then held (:func:`mark_warm`, a small JSON file per planner in
``warm/``), and the planner is warm while that record and every index file it lists exist. The command
line says "compiling bcaco's kernels once (about N s)…" before a cold warm-up; N is the time the last
compilation of those planners took (in any cache folder), else :data:`COMPILE_S`.

This module must run before any kernel is decorated, so ``bcaco/__init__.py`` imports it first.
"""

from __future__ import annotations

import functools
import importlib.machinery
import json
import os
import sys
import types
from collections.abc import Iterable
from pathlib import Path

from ._jit_load import ThenLoader, WrappedLoader, defer_first_load, find_spec_elsewhere

PACKAGE_DIR = Path(__file__).resolve().parent


def source_hash(package_dir: Path) -> str:
    import hashlib  # here: OpenSSL's start-up is for when numba is imported, not `import bcaco`

    h = hashlib.sha1()
    for path in sorted(package_dir.rglob("*.py")):
        h.update(path.relative_to(package_dir).as_posix().encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


def cache_key(package_dir: Path = PACKAGE_DIR) -> str:
    """The cache folder's name: the source hash, the Python and the numba version."""
    import numba  # here: importing numba must wait until configure() has set up its environment

    return f"{source_hash(package_dir)}-py{sys.version_info[0]}{sys.version_info[1]}-numba{numba.__version__}"


def _package_locator():
    """numba's cache locator for bcaco's own files (built lazily: it subclasses a numba class)."""
    from numba.core import caching, config  # here: after configure() set up numba's environment

    class PackageCacheLocator(caching.UserProvidedCacheLocator):
        """Cache a bcaco source file under ``config.CACHE_DIR / <its folder inside the package>``."""

        def __init__(self, py_func, py_file):
            super().__init__(py_func, py_file)
            rel = _folder_in_package(py_file)
            assert rel is not None  # from_function checked it
            self._cache_path = os.path.join(config.CACHE_DIR, "bcaco", *rel)

        @classmethod
        def from_function(cls, py_func, py_file):
            if not config.CACHE_DIR or _folder_in_package(py_file) is None:
                return None
            return super().from_function(py_func, py_file)

        def ensure_cache_path(self):
            # numba creates and writes a test file for every function it decorates: once a folder is enough
            path = self.get_cache_path()
            if path not in _ENSURED:
                super().ensure_cache_path()
                _ENSURED.add(path)

    return PackageCacheLocator


#: The cache folders found writable in this process (see ``PackageCacheLocator.ensure_cache_path``).
_ENSURED: set[str] = set()


@functools.cache
def _folder_in_package(py_file: str) -> tuple[str, ...] | None:
    """The folder of ``py_file`` inside the package, as parts (``("planners",)``), or None when the file is
    not bcaco's (computed once per file: every kernel of a module asks)."""
    try:
        return Path(py_file).resolve().parent.relative_to(PACKAGE_DIR).parts
    except (ValueError, OSError):
        return None


def configure() -> str | None:
    """Set numba's cache folder for this process (unless ``NUMBA_CACHE_DIR`` is set); returns it."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return None
    # numba is imported by now: this runs right after its package has loaded (see _ConfigureOnImport)
    from numba.core import caching, config

    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "bcaco" / "numba"
    folder = base / cache_key()
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:
        return None  # unwritable home: numba falls back to its own locations
    config.CACHE_DIR = str(folder)
    locator = _package_locator()
    if locator not in caching.CacheImpl._locator_classes:
        caching.CacheImpl._locator_classes.insert(0, locator)
    return str(folder)


#: bcaco's numba cache folder for this process, set by :func:`configure` when numba is first imported (None
#: before that, and when bcaco does not manage the cache); :func:`current_cache_dir` waits for it.
CACHE_DIR: str | None = None
_configured = False


def _configure_once() -> None:
    global CACHE_DIR, _configured
    if not _configured:
        _configured = True
        CACHE_DIR = configure()
        if os.environ.get("BCACO_NUMBA_FULL_LOAD") != "1":
            defer_first_load(CACHE_DIR)


def current_cache_dir() -> str | None:
    """:data:`CACHE_DIR`, after importing numba (which configures it) if that has not happened yet."""
    if not _configured:
        import numba  # noqa: F401  (here: its import runs configure(), see _ConfigureOnImport)

        _configure_once()  # also when the finder was bypassed
    return CACHE_DIR


class _ConfigureOnImport:
    """When ``numba`` is first imported, run :func:`configure` right after its package has loaded (before
    the importing module, one of bcaco's kernel modules, goes on to decorate its kernels)."""

    def find_spec(self, name, path=None, target=None):
        if name != "numba":
            return None
        sys.meta_path.remove(self)
        spec = find_spec_elsewhere(name, path, target)
        if spec is None or spec.loader is None:
            return spec
        spec.loader = ThenLoader(spec.loader, _configure_once)  # type: ignore[assignment]
        return spec


def configure_on_import() -> None:
    """Install :class:`_ConfigureOnImport` (once), or configure now when numba is imported already."""
    if "numba" in sys.modules:
        _configure_once()
    elif not any(isinstance(f, _ConfigureOnImport) for f in sys.meta_path):
        sys.meta_path.insert(0, _ConfigureOnImport())


BLAS_MODULE = "scipy.linalg.cython_blas"


class _DeferBlasProbe:
    """While ``numba.np.arraymath`` is first imported, answer its BLAS probe with a placeholder module."""

    def find_spec(self, name, path=None, target=None):
        if name != "numba.np.arraymath":
            return None
        sys.meta_path.remove(self)
        spec = importlib.machinery.PathFinder.find_spec(name, path)
        if spec is None or spec.loader is None:
            return spec
        spec.loader = _ProbeLoader(spec.loader)  # type: ignore[assignment]
        return spec


class _ProbeLoader(WrappedLoader):
    """``inner``, executing the module with the placeholder in place."""

    def exec_module(self, module):
        placeholder = None
        if BLAS_MODULE not in sys.modules:
            placeholder = types.ModuleType(BLAS_MODULE)
            placeholder.__doc__ = "bcaco: placeholder for numba's import-time BLAS probe"
            sys.modules[BLAS_MODULE] = placeholder
        try:
            self.inner.exec_module(module)
        finally:
            if placeholder is not None and sys.modules.get(BLAS_MODULE) is placeholder:
                del sys.modules[BLAS_MODULE]


def defer_blas_probe() -> bool:
    """Install the finder of the module docstring (once; not when numba's CPU target is loaded already, or
    when ``BCACO_NUMBA_BLAS_PROBE=1``). Returns whether it is installed."""
    if os.environ.get("BCACO_NUMBA_BLAS_PROBE") == "1" or "numba.np.arraymath" in sys.modules:
        return False
    if not any(isinstance(f, _DeferBlasProbe) for f in sys.meta_path):
        sys.meta_path.insert(0, _DeferBlasProbe())
    return True


#: Seconds a planner's first warm-up took in a fresh cache on this project's 2-core VM (load ~2; the first
#: planner also compiles the shared geometry kernels), for the estimate when nothing was measured here.
COMPILE_S = {"astar": 20.0, "theta-star": 2.0, "exact": 20.0, "aco": 12.0, "iaco": 3.0, "tdi-msaco": 3.0,
             "bc-aco": 13.0}  # fmt: skip
WARM_FOLDER = "warm"
#: A recorded warm-up shorter than this (seconds) loaded its kernels rather than compiled them.
LOADED_S = 1.0


def _marker(cache_dir: str | os.PathLike, planner: str) -> Path:
    return Path(cache_dir) / WARM_FOLDER / f"{planner}.json"


def _index_files(cache_dir: str | os.PathLike) -> list[str]:
    root = Path(cache_dir) / "bcaco"
    return sorted(p.relative_to(cache_dir).as_posix() for p in root.rglob("*.nbi")) if root.is_dir() else []


def is_warm(planner: str, cache_dir: str | None = None) -> bool | None:
    """Whether ``planner``'s kernels are in bcaco's numba cache (see the module docstring); ``None`` when
    bcaco does not manage the cache (``NUMBA_CACHE_DIR`` set, or no writable cache folder)."""
    cache_dir = cache_dir or current_cache_dir()
    if not cache_dir:
        return None
    try:
        record = json.loads(_marker(cache_dir, planner).read_text(encoding="utf-8"))
        files = list(record["index"])
    except (OSError, ValueError, KeyError, TypeError):
        return False
    return all((Path(cache_dir) / f).is_file() for f in files)


def mark_warm(planner: str, seconds: float, cache_dir: str | None = None) -> None:
    """Record that ``planner``'s warm-up filled the cache (it took ``seconds``); errors are ignored (the
    record only decides whether a message is printed)."""
    cache_dir = cache_dir or current_cache_dir()
    if not cache_dir:
        return
    path = _marker(cache_dir, planner)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(json.dumps({"seconds": float(seconds), "index": _index_files(cache_dir)}), "utf-8")
        os.replace(tmp, path)
    except OSError:
        pass


def compile_estimate(planners: Iterable[str], cache_dir: str | None = None) -> float:
    """Seconds the first warm-up of ``planners`` may take: each one's last measured compilation in any of
    bcaco's cache folders (the newest), else :data:`COMPILE_S`. A warm-up recorded as shorter than
    :data:`LOADED_S` found its kernels compiled already (by another process sharing the folder) and is
    no measure of a compilation: older records are read instead."""
    cache_dir = cache_dir or current_cache_dir()
    folders = []
    if cache_dir:
        try:
            folders = sorted(Path(cache_dir).parent.iterdir(), key=lambda d: d.stat().st_mtime, reverse=True)
        except OSError:
            folders = []
    total = 0.0
    for name in dict.fromkeys(planners):
        seconds = None
        for folder in folders:
            try:
                recorded = float(json.loads(_marker(folder, name).read_text(encoding="utf-8"))["seconds"])
            except (OSError, ValueError, KeyError, TypeError):
                continue
            if recorded >= LOADED_S:
                seconds = recorded
                break
        total += COMPILE_S.get(name, 5.0) if seconds is None else seconds
    return total


os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")  # before numba's threading layer reads it
defer_blas_probe()
configure_on_import()
