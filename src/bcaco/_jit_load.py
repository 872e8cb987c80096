"""What numba's loads of bcaco's cached kernels skip (:func:`defer_first_load`), and the import hooks of
:mod:`bcaco._jit_cache` and this module (:class:`ThenLoader`).

Loading a kernel from the cache, numba does more than loading compiled code needs. For *bcaco's own*
kernels (every other function, and every compilation, as numba does), :func:`defer_first_load` skips:

* **The target refresh.** numba first refreshes its CPU target: it imports and installs every typing and
  lowering registry it has (``numba.np.arraymath``, ``numba.typed``, ``numba.np.random``, ... — about as
  long as importing numba itself), and scans every installed distribution for ``numba_extensions`` entry
  points. Loading compiled code needs numba's runtime (NRT) only; the extensions are initialised as numba
  does for every other function.
* **Compiling the runtime's module.** The runtime's first initialisation compiles a small LLVM module (the
  reference counts and atomics every kernel calls) from IR to machine code, in every process. Its object
  code is kept in bcaco's cache folder (``nrt-<digest>.nbc``), under the digest of that IR and of the
  codegen's target (:func:`_nrt_library`: built again, identical, whenever either differs); the runtime
  then initialises as numba's own code does, with this module.
* **Importing numba modules for their globals.** A kernel's machine code points at an ``Environment`` for
  each function compiled into it, numba's array constructors among them, and numba rebuilds each one
  around the globals of the module that defined the function, importing it: ``numba.np.arrayobj`` and what
  it imports take longer than loading every kernel of a plan. Only object-mode code reads those globals
  (bcaco's kernels are nopython, as are numba's own implementations), so the environment of a numba module
  not imported yet gets that module's namespace before the module runs: a module object made now, which
  becomes the module when it is imported (:class:`_ModuleOnImport`). Pickling and ``can_cache`` read its
  ``__name__``, which it has from the start.
* **Parsing the linking bitcode.** A cached library carries its LLVM bitcode beside its object code, for
  functions compiled later that call it; parsing it takes most of a large kernel's load. numba parses it
  on load to list the library's symbols; those are kept beside the cache (``symbols/<digest>.json``, from
  the first load of that bitcode, which parses it as numba does), and the bitcode is parsed when a library
  is first linked against (:func:`_unserialize`).

Also, for every function: numba's first typing of an array argument imports ``numpy.ma`` (to refuse masked
arrays), about as long as loading three small kernels. For an exact ``ndarray``, which no masked array is,
:func:`_typeof_exact_ndarrays` runs numba's own code with a ``numpy`` whose ``ma.MaskedArray`` is a class
nothing is an instance of, so the answer is numba's, without the import; subclasses (masked arrays among
them) go to numba's code as they are.

``BCACO_NUMBA_FULL_LOAD=1`` keeps numba's own behaviour for all five. Where numba's internals differ from
what these rely on, numba's own path runs.

This module imports no numba at import time (:mod:`bcaco._jit_cache` imports it before numba).
"""

from __future__ import annotations

import contextlib
import functools
import importlib.machinery
import json
import os
import pickle
import sys
import types
import weakref
from pathlib import Path

#: The runtime module's object code in bcaco's cache folder, and the libraries' symbol lists (a folder).
NRT_FILE = "nrt-{digest}.nbc"
SYMBOLS_FOLDER = "symbols"


def _is_bcaco(py_func) -> bool:
    """Whether ``py_func`` is one of bcaco's kernels."""
    return getattr(py_func, "__module__", "").startswith("bcaco.")


def defer_first_load(cache_dir: str | None) -> None:
    """Load bcaco's own cached kernels without what the module docstring lists, once installed; every other
    function, and every compilation, as numba does. ``cache_dir`` is bcaco's cache folder (None when
    bcaco does not manage the cache: the runtime is compiled and the bitcode parsed as numba does)."""
    from numba.core import caching, dispatcher  # here: numba is imported by now (configure ran)
    from numba.core.runtime import rtsys

    load = caching.Cache.load_overload
    init = getattr(dispatcher.Dispatcher, "_compilation_chain_init_hook", None)
    if getattr(load, "_bcaco", False) or init is None or not hasattr(rtsys, "initialize"):
        return  # installed already, or a numba whose internals differ: its own behaviour
    rebuild_env = _env_rebuilder()

    def load_overload(self, sig, target_context):
        if not _is_bcaco(getattr(self, "_py_func", None)):
            return load(self, sig, target_context)
        # numba calls target_context.refresh() first; of that, loading compiled code needs the runtime only.
        # (Dispatcher.compile holds numba's compiler lock around this call, so nothing else compiles or
        # loads meanwhile.)
        codegen = target_context.codegen()
        target_context.refresh = lambda: _initialize_runtime(target_context, cache_dir)
        if cache_dir is not None and _can_defer_bitcode(codegen):
            codegen.unserialize_library = functools.partial(_unserialize, codegen, cache_dir)
        with rebuild_env():
            try:
                return load(self, sig, target_context)
            finally:
                del target_context.refresh
                codegen.__dict__.pop("unserialize_library", None)

    load_overload._bcaco = True  # type: ignore[attr-defined]
    caching.Cache.load_overload = load_overload
    _typeof_exact_ndarrays()

    def init_hook(self):
        if not _is_bcaco(self.py_func):  # bcaco's kernels use no numba extension
            init(self)

    dispatcher.Dispatcher._compilation_chain_init_hook = init_hook  # type: ignore[attr-defined]


def _typeof_exact_ndarrays() -> None:
    """Type exact ndarrays without importing ``numpy.ma`` (see the module docstring); numba's own code
    where its typeof of arrays is not the plain function this expects."""
    import numpy as np  # here: numba, and so numpy, is imported by now
    from numba.core.typing import typeof  # here: as numpy

    impl = getattr(typeof.typeof_impl, "registry", {}).get(np.ndarray)
    if not isinstance(impl, types.FunctionType) or getattr(impl, "_bcaco", False) or impl.__closure__:
        return
    code = impl.__code__
    if "np" not in code.co_names:
        return
    numpy_without_ma = _NumpyWithoutMa(np)
    exact = types.FunctionType(code, {**impl.__globals__, "np": numpy_without_ma}, impl.__name__)

    def typeof_ndarray(val, c):
        return exact(val, c) if type(val) is np.ndarray else impl(val, c)

    typeof_ndarray._bcaco = True  # type: ignore[attr-defined]
    typeof.typeof_impl.register(np.ndarray)(typeof_ndarray)


class _NoInstances:
    """A class no array is an instance of (as no exact ndarray is a masked array)."""


class _NumpyWithoutMa:
    """``numpy``, but for ``ma``: a namespace whose ``MaskedArray`` is :class:`_NoInstances`."""

    ma = types.SimpleNamespace(MaskedArray=_NoInstances)

    def __init__(self, numpy: types.ModuleType) -> None:
        self._numpy = numpy

    def __getattr__(self, name: str):
        return getattr(self._numpy, name)


# --------------------------------------------------------------------------------------------------
# the runtime's module
# --------------------------------------------------------------------------------------------------


def _initialize_runtime(ctx, cache_dir: str | None) -> None:
    """``rtsys.initialize(ctx)``, its module loaded from ``cache_dir`` when there (:func:`_nrt_library`)."""
    from numba.core.runtime import nrtdynmod, rtsys  # here: numba is imported by now

    compile_nrt = getattr(nrtdynmod, "compile_nrt_functions", None)
    usable = compile_nrt is not None and hasattr(nrtdynmod, "create_nrt_module")
    if getattr(rtsys, "_init", True) or cache_dir is None or not usable:
        rtsys.initialize(ctx)
        return
    # rtsys.initialize registers the runtime's C helpers, then builds the module with this function: it is
    # replaced for that one call (the compiler lock is held, see defer_first_load)
    nrtdynmod.compile_nrt_functions = functools.partial(_nrt_library, cache_dir=cache_dir)
    try:
        rtsys.initialize(ctx)
    finally:
        nrtdynmod.compile_nrt_functions = compile_nrt


def _nrt_library(ctx, cache_dir: str):
    """The runtime's library as ``nrtdynmod.compile_nrt_functions(ctx)`` builds it, its object code read
    from ``cache_dir`` when that holds it for the same IR and target, else compiled and stored there."""
    from numba.core.runtime import nrtdynmod  # here: numba is imported by now

    codegen = ctx.codegen()
    ir_module, library = nrtdynmod.create_nrt_module(ctx)
    key = repr((str(ir_module), codegen.magic_tuple()))
    digest = _sha1(key.encode())[:16]
    path = Path(cache_dir) / NRT_FILE.format(digest=digest)
    try:
        stored_key, state = pickle.loads(path.read_bytes())
    except (OSError, ValueError, TypeError, EOFError, pickle.UnpicklingError):
        stored_key = state = None  # not stored yet (or unreadable): compiled below
    if stored_key == key:
        try:
            return codegen.unserialize_library(state)
        except Exception:  # a damaged file: compiled below, as numba would
            pass
    library.enable_object_caching()
    library.add_ir_module(ir_module)
    library.finalize()
    _write_atomic(path, pickle.dumps((key, library.serialize_using_object_code()), protocol=4))
    return library


def _sha1(data: bytes) -> str:
    import hashlib  # here: OpenSSL's start-up is for when kernels load, not `import bcaco`

    return hashlib.sha1(data).hexdigest()


def _write_atomic(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file (concurrent writers each write whole files);
    errors are ignored (the file only saves time)."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f"{path.name}.{os.getpid()}.tmp")
        tmp.write_bytes(data)
        os.replace(tmp, path)
    except OSError:
        pass


# --------------------------------------------------------------------------------------------------
# the linking bitcode
# --------------------------------------------------------------------------------------------------

#: What :func:`_unserialize` uses of a numba code library and its codegen.
_LIBRARY_NEEDS = ("enable_object_caching", "_set_compiled_object", "_finalize_final_module",
                  "_ensure_finalized")  # fmt: skip


def _can_defer_bitcode(codegen) -> bool:
    engine = getattr(codegen, "_engine", None)
    cls = getattr(codegen, "_library_class", None)
    return (
        isinstance(getattr(engine, "_defined_symbols", None), set)
        and cls is not None
        and all(hasattr(cls, name) for name in _LIBRARY_NEEDS)
    )


def _unserialize(codegen, cache_dir: str, state):
    """``codegen.unserialize_library(state)`` without parsing the library's linking bitcode, when its
    symbols are listed in ``cache_dir`` (else as numba does, listing them for the next load)."""
    name, kind, data = state
    if kind != "object":
        return type(codegen).unserialize_library(codegen, state)
    object_code, bitcode = data
    digest = _sha1(bitcode)
    path = Path(cache_dir) / SYMBOLS_FOLDER / f"{digest}.json"
    try:
        record = json.loads(path.read_text(encoding="utf-8"))
        symbols = record["symbols"] if record["bitcode"] == digest else None
    except (OSError, ValueError, KeyError, TypeError):
        symbols = None
    if not isinstance(symbols, list):
        library = type(codegen).unserialize_library(codegen, state)
        module = getattr(library, "_shared_module", None)  # numba's _load_defined_symbols read these off it
        if module is not None:
            values = [*module.functions, *module.global_variables]
            names = sorted(v.name for v in values if not v.is_declaration)
            _write_atomic(path, json.dumps({"bitcode": digest, "symbols": names}).encode())
        return library
    # numba's CPUCodeLibrary._unserialize for object code, the bitcode left for the first link
    library = codegen.create_library(name)
    library.enable_object_caching()
    library._set_compiled_object(object_code)
    library._get_module_for_linking = _linking_module(library, bitcode)
    library._finalize_final_module()
    codegen._engine._defined_symbols.update(symbols)  # as numba's _load_defined_symbols from the bitcode
    return library


def _linking_module(library, bitcode: bytes):
    """``library._get_module_for_linking`` of a library loaded by :func:`_unserialize`: its bitcode,
    parsed on the first call (as numba's load would have)."""
    ref = weakref.ref(library)  # (the library holds this function: no cycle through it)

    def linking_module():
        import llvmlite.binding as ll  # here: numba, and so llvmlite, is imported by now

        lib = ref()
        assert lib is not None
        lib._ensure_finalized()
        if lib._shared_module is None:
            lib._shared_module = ll.parse_bitcode(bitcode)
        return lib._shared_module

    return linking_module


# --------------------------------------------------------------------------------------------------
# the environments' globals
# --------------------------------------------------------------------------------------------------


def _env_rebuilder():
    """A context manager under which numba's environments of modules not imported yet are rebuilt
    without importing them (see the module docstring); a no-op where numba's internals differ."""
    from numba.core import environment  # here: numba is imported by now

    rebuild = getattr(environment, "_rebuild_env", None)
    env_cls = getattr(environment, "Environment", None)
    lookup = getattr(environment, "lookup_environment", None)
    if rebuild is None or env_cls is None or lookup is None or not hasattr(env_cls, "_memo"):
        return contextlib.nullcontext

    def rebuild_env(modname, consts, env_name):
        if not isinstance(modname, str) or not modname.startswith("numba.") or modname in sys.modules:
            return rebuild(modname, consts, env_name)
        env = lookup(env_name)
        if env is not None:
            return env
        namespace = _ModuleOnImport.namespace(modname)
        imported = sys.modules.get(modname)
        if imported is not None and imported.__dict__ is not namespace:  # by another thread, just now
            return rebuild(modname, consts, env_name)
        # numba's _rebuild_env, with the namespace of the module to be instead of the module
        env = env_cls(namespace)
        env.consts[:] = consts
        env.env_name = env_name
        env_cls._memo[env_name] = env
        return env

    @contextlib.contextmanager
    def lazy_envs():
        # pickle finds numba.core.environment._rebuild_env by name when it loads an environment
        environment._rebuild_env = rebuild_env
        try:
            yield
        finally:
            environment._rebuild_env = rebuild

    return lazy_envs


class _ModuleOnImport:
    """A finder holding module objects made before their import (:meth:`namespace`): when one of those
    modules is imported, its code runs in that module object, which becomes the module."""

    def __init__(self) -> None:
        self.modules: dict[str, types.ModuleType] = {}

    @classmethod
    def namespace(cls, name: str) -> dict:
        """The namespace module ``name`` will run in (the finder installed first, once)."""
        finder = next((f for f in sys.meta_path if isinstance(f, cls)), None)
        if finder is None:
            finder = cls()
            sys.meta_path.insert(0, finder)
        module = finder.modules.get(name)
        if module is None:
            module = finder.modules[name] = types.ModuleType(name)
        return module.__dict__

    def find_spec(self, name, path=None, target=None):
        module = self.modules.pop(name, None)
        if module is None:
            return None
        if not self.modules and self in sys.meta_path:
            sys.meta_path.remove(self)
        spec = find_spec_elsewhere(name, path, target, skip=self)
        if spec is not None and spec.loader is not None:
            spec.loader = _PremadeLoader(spec.loader, module)  # type: ignore[assignment]
        return spec


class WrappedLoader:
    """A loader that is ``inner`` (the base of the loaders below and of :mod:`._jit_cache`'s)."""

    def __init__(self, inner):
        self.inner = inner

    def __getattr__(self, name):
        return getattr(self.inner, name)

    def create_module(self, spec):
        return self.inner.create_module(spec)

    def exec_module(self, module):
        self.inner.exec_module(module)


class ThenLoader(WrappedLoader):
    """A loader that runs ``then()`` after ``inner`` has executed the module (and is ``inner`` otherwise)."""

    def __init__(self, inner, then):
        super().__init__(inner)
        self.then = then

    def exec_module(self, module):
        self.inner.exec_module(module)
        self.then()


class _PremadeLoader(WrappedLoader):
    """``inner``, creating the module as ``module`` (made before the import) where ``inner`` would let the
    import system make a plain one; otherwise ``module``'s namespace gets the module's after it ran."""

    def __init__(self, inner, module: types.ModuleType):
        super().__init__(inner)
        self.module = module

    def create_module(self, spec):
        made = self.inner.create_module(spec)
        return self.module if made is None else made

    def exec_module(self, module):
        self.inner.exec_module(module)
        if module is not self.module:
            self.module.__dict__.update(module.__dict__)


def find_spec_elsewhere(name: str, path, target, skip=None) -> importlib.machinery.ModuleSpec | None:
    """The spec the other finders of ``sys.meta_path`` (not ``skip``) give for ``name``."""
    for finder in list(sys.meta_path):  # (a finder may remove itself from it)
        find = getattr(finder, "find_spec", None) if finder is not skip else None
        spec = find(name, path, target) if find is not None else None
        if spec is not None:
            return spec
    return None
