"""Declared node parameters: one reader per node, with units, defaults and ranges in one place.

A node lists its parameters as ``Param`` entries and calls ``read_params(spec, getter)`` once;
the getter is ``rospy.get_param`` in a node and a dict lookup in tests, so this stays ROS-free.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

_MISSING = object()


class ParamError(ValueError):
    """A parameter is missing, of the wrong type or out of range (the message names it)."""


@dataclass(frozen=True)
class Param:
    name: str                       # private name, e.g. "sensor_model/max_range"
    default: Any = _MISSING         # _MISSING = required
    description: str = ""           # what it is, with units
    lo: float | None = None         # inclusive range for numbers
    hi: float | None = None

    def convert(self, value: Any) -> Any:
        kind = type(self.default) if self.default is not _MISSING else None
        if kind is bool and not isinstance(value, bool):
            raise ParamError(f"parameter ~{self.name} must be true or false, got {value!r}")
        if kind in (int, float):
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ParamError(f"parameter ~{self.name} must be a number, got {value!r}")
            if kind is int and float(value) != int(value):
                raise ParamError(f"parameter ~{self.name} must be a whole number, got {value!r}")
            value = kind(value)
            if isinstance(value, float) and not math.isfinite(value):
                raise ParamError(f"parameter ~{self.name} must be finite, got {value!r}")
            if (self.lo is not None and value < self.lo) or (self.hi is not None and value > self.hi):
                raise ParamError(f"parameter ~{self.name} = {value} is outside [{self.lo}, {self.hi}]"
                                 f" ({self.description})")
        elif kind is str and not isinstance(value, str):
            raise ParamError(f"parameter ~{self.name} must be a string, got {value!r}")
        return value


def read_params(spec: list[Param], getter: Callable[..., Any]) -> dict[str, Any]:
    """Read every declared parameter once; required ones fail loudly with their name.

    ``getter(name, default)`` is called with private names (``~name``); returns a dict keyed by
    the names without ``~`` and with ``/`` replaced by ``_``.
    """
    out: dict[str, Any] = {}
    for p in spec:
        value = getter("~" + p.name, _MISSING)
        if value is _MISSING:
            if p.default is _MISSING:
                raise ParamError(f"required parameter ~{p.name} is not set ({p.description})")
            value = p.default
        out[p.name.replace("/", "_")] = p.convert(value)
    return out


def check_declared(spec: list[Param], names) -> None:
    """ParamError naming the first of ``names`` (private names without ``~``, e.g.
    ``mission/budget_m``) that ``spec`` does not declare: a typo in a parameter file stops the
    node at start instead of leaving the default in force without a word."""
    import difflib
    declared = [p.name for p in spec]
    bad = sorted(set(str(n).strip("/") for n in names) - set(declared))
    if bad:
        close = difflib.get_close_matches(bad[0], declared, n=1)
        raise ParamError(f"unknown parameter ~{bad[0]}" + (f" (did you mean ~{close[0]}?)" if close else "")
                         + (f" and {len(bad) - 1} more ({', '.join('~' + b for b in bad[1:])})" if len(bad) > 1 else ""))


def describe(spec: list[Param]) -> str:
    """Markdown lines `name (type, default)`: description, for READMEs and --help."""
    lines = []
    for p in spec:
        d = "required" if p.default is _MISSING else repr(p.default)
        t = type(p.default).__name__ if p.default is not _MISSING else "any"
        rng = f" [{p.lo}, {p.hi}]" if p.lo is not None or p.hi is not None else ""
        lines.append(f"- `~{p.name}` ({t}, {d}){rng}: {p.description}")
    return "\n".join(lines)
