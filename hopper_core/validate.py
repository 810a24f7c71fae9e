"""Argument checks shared by both packages: errors name the parameter, value and range."""

from __future__ import annotations

import argparse
import dataclasses
import math
import os
import types
import typing
from collections.abc import Mapping
from numbers import Real
from typing import Any


def parse_out_dir(description: str, default: str, argv: list[str] | None) -> str:
    """The one optional argument of a script that writes pictures: ``out_dir`` (``default``
    if not given); ``--help`` prints usage, and an existing file is refused in one line."""
    ap = argparse.ArgumentParser(description=description)
    ap.add_argument("out_dir", nargs="?", default=default,
                    help=f"directory for the pictures (default {default})")
    out_dir = ap.parse_args(argv).out_dir
    if os.path.exists(out_dir) and not os.path.isdir(out_dir):
        ap.error(f"out_dir {out_dir!r} is a file: give a directory")
    return str(out_dir)


def check_real(
    name: str,
    value: object,
    *,
    lo: float = -math.inf,
    hi: float = math.inf,
    lo_open: bool = False,
    hi_open: bool = False,
    bounded_by: str = "",
) -> float:
    """Return ``value`` as a float if it is a finite real number in the given range.

    Raises ValueError naming ``name``, the value received and the valid range otherwise.
    Bounds are closed unless ``lo_open``/``hi_open``; infinite bounds are always open.
    ``bounded_by`` names what a bound follows from (other parameters), so the message
    names them too.
    """
    left = "(" if (lo_open or math.isinf(lo)) else "["
    right = ")" if (hi_open or math.isinf(hi)) else "]"
    valid = f"{left}{lo:g}, {hi:g}{right}"
    if isinstance(value, bool) or not isinstance(value, Real):
        raise ValueError(f"{name}={value!r} is not a real number; valid range {valid}")
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{name}={value!r} is not finite; valid range {valid}")
    below = v <= lo if lo_open else v < lo
    above = v >= hi if hi_open else v > hi
    if below or above:
        why = f", set by {bounded_by}" if bounded_by else ""
        raise ValueError(f"{name}={value!r} is outside the valid range {valid}{why}")
    return v


def check_int(name: str, value: object, *, lo: int, hi: int | None = None) -> int:
    """Return ``value`` if it is an integer in [lo, hi]; ValueError naming it otherwise."""
    valid = f"[{lo}, {'inf' if hi is None else hi}]"
    if isinstance(value, bool) or not isinstance(value, int):
        raise ValueError(f"{name}={value!r} is not an integer; valid range {valid}")
    if value < lo or (hi is not None and value > hi):
        raise ValueError(f"{name}={value!r} is outside the valid range {valid}")
    return value


def check_choice(name: str, value: object, choices: tuple[str, ...]) -> str:
    """Return ``value`` if it is one of ``choices``; ValueError listing them otherwise."""
    if value not in choices:
        raise ValueError(f"{name}={value!r} is not one of {', '.join(map(repr, choices))}")
    return value  # type: ignore[return-value]


def check_types(values: Mapping[str, object], hints: Mapping[str, Any]) -> None:
    """ValueError for the first of ``values`` that is not of its type in ``hints`` (as
    ``typing.get_type_hints`` gives them): str, bool, int (not bool), float (any real but
    bool), ``tuple[X, Y]`` (a tuple of that length), ``X | None``, a class, or another
    generic (``dict[str, Any]``: a dict, its items unchecked)."""
    for name, value in values.items():
        hint = hints[name]
        if not _is_a(value, hint):
            raise ValueError(f"{name}={value!r} is not {_describe(hint)}")


def check_fields(obj: Any) -> None:
    """:func:`check_types` of every field of the dataclass instance ``obj``."""
    values = {f.name: getattr(obj, f.name) for f in dataclasses.fields(obj)}
    check_types(values, type_hints(type(obj)))


_HINTS: dict[Any, dict[str, Any]] = {}


def type_hints(owner: Any) -> dict[str, Any]:
    """``typing.get_type_hints`` of a class or function, evaluated once."""
    if owner not in _HINTS:
        _HINTS[owner] = typing.get_type_hints(owner)
    return _HINTS[owner]


def _is_a(value: object, hint: Any) -> bool:
    origin = typing.get_origin(hint)
    if origin in (types.UnionType, typing.Union):
        return any(_is_a(value, arm) for arm in typing.get_args(hint))
    if origin is tuple:
        arms = typing.get_args(hint)
        if len(arms) == 2 and arms[1] is Ellipsis:
            return isinstance(value, tuple) and all(_is_a(v, arms[0]) for v in value)
        return (isinstance(value, tuple) and len(value) == len(arms)
                and all(_is_a(v, arm) for v, arm in zip(value, arms, strict=True)))
    if isinstance(origin, type):  # dict[str, Any], list[int]: the container's type only
        return isinstance(value, origin)
    if hint is type(None):
        return value is None
    if hint is float:
        return isinstance(value, Real) and not isinstance(value, bool)
    if hint is int:
        return isinstance(value, int) and not isinstance(value, bool)
    if hint is Any:
        return True
    if isinstance(hint, type):  # bool, str, or a class
        return isinstance(value, hint)
    raise TypeError(f"check_types does not know the annotation {hint!r}")


_NAMES = {float: "a real number", int: "an integer", bool: "True or False", str: "a string",
          type(None): "None"}
_PLURALS = {float: "real numbers", int: "integers", bool: "booleans", str: "strings"}


def _describe(hint: Any) -> str:
    origin = typing.get_origin(hint)
    if origin in (types.UnionType, typing.Union):
        return " or ".join(_describe(arm) for arm in typing.get_args(hint))
    if origin is tuple:
        arms = typing.get_args(hint)
        if len(arms) == 2 and arms[1] is Ellipsis:
            return f"a tuple of {_PLURALS.get(arms[0], _describe(arms[0]))}"
        if len(set(arms)) == 1 and arms[0] in _PLURALS:
            return f"a tuple of {len(arms)} {_PLURALS[arms[0]]}"
        return f"a tuple ({', '.join(_describe(a) for a in arms)})"
    if isinstance(origin, type):
        return f"a {origin.__name__}"
    return _NAMES.get(hint) or f"a {getattr(hint, '__name__', hint)}"
