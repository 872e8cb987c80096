"""Planner parameters: :func:`param` declares one with its range (OMPL's ``declareParam``), and
:class:`Params`, the base of every planner's frozen parameter dataclass, validates and parses them; the
same declaration drives the CLI's ``--param``, the ROS node's ``params``, ``bcaco planners`` and the error
for unknown names. :func:`parse_param_items` reads parameters given as ``KEY=VALUE`` text, for both front
ends."""

from __future__ import annotations

import dataclasses
import math
import types
import typing
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, ClassVar, NamedTuple

import numpy as np

from ..errors import InputError

#: Finite ranges of the iteration- and ant-like parameters every planner shares: a run's time and its
#: per-iteration bookkeeping grow with them, so a typo such as ``iterations=1e8`` is refused, not run.
MAX_ITERATIONS = 10**6
MAX_ANTS = 10**5
#: Longest move in cells (Chebyshev radius) a multi-step or radius-bounded planner may be given.
MAX_STEP = 10**4
#: Largest candidate cache, in MiB (1 TiB).
MAX_CACHE_MB = 2**20


def param(
    default: Any,
    *,
    help: str,
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
    high_open: bool = False,
    choices: Sequence[str] | None = None,
) -> Any:
    """Declare a planner parameter with its range (OMPL's ``declareParam``), for a ``Params`` dataclass."""
    meta = dict(help=help, low=low, high=high, low_open=low_open, high_open=high_open, choices=choices)
    return field(default=default, metadata=meta)


@dataclass(frozen=True)
class ParamSpec:
    """Description of one parameter, for listings and sweeps."""

    name: str
    type: str
    default: Any
    help: str
    range: str

    def as_dict(self) -> dict:
        return dataclasses.asdict(self)


def _type_info(tp: Any) -> tuple[type, bool]:
    """(base type, optional) of an annotation like ``int`` or ``float | None``."""
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if len(args) == 1:
            return args[0], True
    return tp, False


def _bound_text(v: float) -> str:
    """A range bound as written: whole numbers in full (``1000000``, not ``1e+06``), others ``:g``."""
    return str(int(v)) if float(v).is_integer() and abs(v) < 1e15 else f"{v:g}"


def _range_text(meta: Mapping, base: type, optional: bool) -> str:
    if meta.get("choices"):
        text = " | ".join(meta["choices"])
    elif base is bool:
        text = "true | false"
    else:
        lo, hi = meta.get("low"), meta.get("high")
        left = "(" if meta.get("low_open") or lo is None else "["
        right = ")" if meta.get("high_open") or hi is None else "]"
        lo_s = "-inf" if lo is None else _bound_text(lo)
        hi_s = "inf" if hi is None else _bound_text(hi)
        text = f"{left}{lo_s}, {hi_s}{right}"
    return text + (" or none" if optional else "")


_TRUE = {"true", "1", "yes", "on"}
_FALSE = {"false", "0", "no", "off"}


class _Field(NamedTuple):
    """What validating one parameter needs, computed once per ``Params`` class (:func:`_fields`)."""

    name: str
    base: type
    optional: bool
    meta: Mapping
    range: str
    default: Any


_FIELDS: dict[type, tuple[_Field, ...]] = {}


def _fields(cls: type) -> tuple[_Field, ...]:
    """The parameters of a ``Params`` class with their resolved types and range texts (cached per class:
    resolving the annotations, ``typing.get_type_hints``, is by far the slowest part of a validation)."""
    info = _FIELDS.get(cls)
    if info is None:
        hints = typing.get_type_hints(cls)
        out = []
        for f in dataclasses.fields(cls):
            base, optional = _type_info(hints[f.name])
            out.append(
                _Field(f.name, base, optional, f.metadata, _range_text(f.metadata, base, optional), f.default)
            )
        info = _FIELDS[cls] = tuple(out)
    return info


@dataclass(frozen=True)
class Params:
    """Base class of every planner's frozen parameter dataclass; validates on construction."""

    #: Filled in by :func:`register`: the planner's registry name, for messages.
    _planner: ClassVar[str] = "planner"

    def __post_init__(self) -> None:
        for f in _fields(type(self)):
            value = getattr(self, f.name)
            checked = self._check(f, value)
            if checked is not value:
                object.__setattr__(self, f.name, checked)

    @classmethod
    def _check(cls, f: _Field, value: Any) -> Any:
        base, optional, meta, rng = f.base, f.optional, f.meta, f.range
        where = f"{cls._planner}: parameter {f.name}"
        if value is None or (optional and isinstance(value, str) and value.strip().lower() == "none"):
            if optional:
                return None
            raise InputError(f"{where} must be set, got none (valid: {rng})")
        if isinstance(value, str):
            value = cls._parse(f.name, base, value.strip(), rng)
        if base is bool:
            if not isinstance(value, (bool, np.bool_)):
                raise InputError(f"{where} must be true or false, got {value!r}")
            return bool(value)
        if base is int:
            if isinstance(value, (bool, np.bool_)) or not isinstance(
                value, (int, np.integer, float, np.floating)
            ):
                raise InputError(f"{where} must be an integer, got {value!r} (valid: {rng})")
            if isinstance(value, (float, np.floating)) and not float(value).is_integer():
                raise InputError(f"{where} must be an integer, got {value!r} (valid: {rng})")
            value = int(value)
        elif base is float:
            numeric = (int, float, np.integer, np.floating)
            if isinstance(value, (bool, np.bool_)) or not isinstance(value, numeric):
                raise InputError(f"{where} must be a number, got {value!r} (valid: {rng})")
            try:
                value = float(value)
            except OverflowError:
                raise InputError(f"{where}={value!r} is too large (valid: {rng})") from None
            if not math.isfinite(value):
                raise InputError(f"{where} must be finite, got {value!r} (valid: {rng})")
        elif base is str:
            if not isinstance(value, str):
                raise InputError(f"{where} must be a string, got {value!r} (valid: {rng})")
        if meta.get("choices") and value not in meta["choices"]:
            raise InputError(f"{where}={value!r} is not valid (valid: {rng})")
        lo, hi = meta.get("low"), meta.get("high")
        if lo is not None and (value < lo or (meta.get("low_open") and value == lo)):
            raise InputError(f"{where}={value!r} is out of range (valid: {rng})")
        if hi is not None and (value > hi or (meta.get("high_open") and value == hi)):
            raise InputError(f"{where}={value!r} is out of range (valid: {rng})")
        return value

    @classmethod
    def _parse(cls, name: str, base: type, text: str, rng: str) -> Any:
        where = f"{cls._planner}: parameter {name}"
        if base is bool:
            t = text.lower()
            if t in _TRUE:
                return True
            if t in _FALSE:
                return False
            raise InputError(f"{where} must be true or false, got {text!r}")
        if base is int:
            try:
                return int(text)
            except ValueError:
                try:
                    v = float(text)
                except ValueError:
                    v = math.nan
                if v.is_integer():
                    return int(v)
                raise InputError(f"{where} must be an integer, got {text!r} (valid: {rng})") from None
        if base is float:
            try:
                return float(text)
            except ValueError:
                raise InputError(f"{where} must be a number, got {text!r} (valid: {rng})") from None
        return text

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any] | None = None) -> Params:
        """Build from keyword values (strings are parsed); unknown names raise, listing the valid ones."""
        values = dict(values or {})
        names = [f.name for f in _fields(cls)]
        unknown = [k for k in values if k not in names]
        if unknown:
            who = cls._planner
            valid = f"valid parameters: {', '.join(names)}" if names else f"{who} takes no parameters"
            raise InputError(f"{who}: unknown parameter {unknown[0]!r}; {valid}")
        return cls(**values)

    @classmethod
    def specs(cls) -> list[ParamSpec]:
        """Every parameter with type, default, help and valid range."""
        return [
            ParamSpec(
                f.name,
                f.base.__name__ + (" | None" if f.optional else ""),
                f.default,
                f.meta.get("help", ""),
                f.range,
            )  # fmt: skip
            for f in _fields(cls)
        ]

    def to_dict(self) -> dict[str, Any]:
        """The parameters by name, a fresh dict (built once per instance: the values are frozen scalars)."""
        kept = self.__dict__.get("_as_dict")
        if kept is None:
            kept = {f.name: getattr(self, f.name) for f in _fields(type(self))}
            object.__setattr__(self, "_as_dict", kept)
        return dict(kept)


def parse_param_items(items: Iterable[str], *, where: str, example: str) -> dict[str, str]:
    """``["KEY=VALUE", ...]`` → ``{KEY: VALUE}``, the keyword values :meth:`Params.from_mapping` takes (it
    parses the strings); keys and values are stripped, and a key may not repeat.

    ``where`` starts each error with the front end's own syntax (``"--param"``, ``"parameter params:"``)
    and ``example`` is a well-formed item in it (``"--param iterations=100"``).
    """
    out: dict[str, str] = {}
    for item in items:
        key, sep, value = item.partition("=")
        key, value = key.strip(), value.strip()
        if not sep or not key:
            raise InputError(f"{where} {item!r} is not KEY=VALUE (e.g. {example})")
        if key in out:
            raise InputError(f"{where} {key} given twice ({key}={out[key]} and {key}={value})")
        out[key] = value
    return out
