"""Declared parameters: each one written once (name, default and so type, unit, range, doc).

A node lists its parameters as ``Param`` entries and calls ``read_params(spec, getter)`` once;
the getter is ``rospy.get_param`` in a node and a dict lookup in tests, so this stays ROS-free.
A library's parameter dataclass is made from its spec by ``params_dataclass``; the package's
YAML files and the README's parameter lists are generated from the specs (``sos_py.common.paramfiles``,
``./sos params --write``).
"""
from __future__ import annotations

import dataclasses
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
    description: str = ""           # what it is (its unit goes in ``unit``)
    lo: float | None = None         # inclusive range for numbers
    hi: float | None = None
    unit: str = ""                  # e.g. "m", "s", "rad/s", "px"; "" = none

    @property
    def kind(self) -> type | None:
        """The parameter's type: its default's (None for a required one)."""
        return type(self.default) if self.default is not _MISSING else None

    @property
    def required(self) -> bool:
        return self.default is _MISSING

    @property
    def key(self) -> str:
        """The name as a Python identifier / dict key (``sensor_model/max_range`` -> ``sensor_model_max_range``)."""
        return self.name.replace("/", "_")

    def doc(self) -> str:
        """``unit, description [lo, hi]`` as the YAML comments and READMEs show it."""
        return ", ".join(x for x in (self.unit, self.description) if x) + _range(self.lo, self.hi)

    def convert(self, value: Any) -> Any:
        kind = self.kind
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
                raise ParamError(f"parameter ~{self.name} = {value} is outside{_range(self.lo, self.hi)}"
                                 f" ({', '.join(x for x in (self.unit, self.description) if x)})")
        elif kind is str and not isinstance(value, str):
            raise ParamError(f"parameter ~{self.name} must be a string, got {value!r}")
        elif kind in (list, tuple):
            if not isinstance(value, (list, tuple)):
                raise ParamError(f"parameter ~{self.name} must be a list, got {value!r}")
            value = kind(value)
        return value


def _range(lo, hi) -> str:
    """`` [lo, hi]``, `` (>= lo)``, `` (<= hi)`` or nothing."""
    if lo is not None and hi is not None:
        return f" [{_num(lo)}, {_num(hi)}]"
    return f" (>= {_num(lo)})" if lo is not None else f" (<= {_num(hi)})" if hi is not None else ""


def _num(x) -> str:
    """A range bound as people write it: 0, 0.5, 1e+06."""
    if x is None:
        return ""
    return f"{x:g}" if isinstance(x, float) else str(x)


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


def describe(spec: list[Param], prefix: str = "~") -> str:
    """Markdown lines ``- `~name` (type, default, unit) [lo, hi]: description``, for READMEs
    (generated between marker comments, see ``sos_py.common.paramfiles``) and --help."""
    lines = []
    for p in spec:
        d = "required" if p.required else f"`{_yaml_scalar(p.default)}`"
        t = p.kind.__name__ if p.kind is not None else "any"
        unit = f", {p.unit}" if p.unit else ""
        lines.append(f"- `{prefix}{p.name}` ({t}, {d}{unit}){_range(p.lo, p.hi)}: {p.description}")
    return "\n".join(lines)


def _yaml_scalar(v) -> str:
    """``v`` as one line of YAML (flow style for lists)."""
    import yaml
    if v == "":
        return '""'
    if isinstance(v, tuple):
        v = list(v)
    return yaml.safe_dump(v, default_flow_style=True, width=10**6).strip().removesuffix("\n...").strip()


# ----------------------------------------------------------------------------- dataclasses
def params_dataclass(spec: list[Param], *, error: type[Exception] = ParamError,
                     what: str = "parameter", frozen: bool = False):
    """Class decorator: the class becomes a dataclass with one field per ``spec`` entry (named
    ``Param.key``, default from the spec), whose ``__post_init__`` converts and range-checks every
    field (``error`` with the message naming ``what`` and the field) before the class's own
    ``__post_init__``; it gains ``SPEC`` and, unless it defines one, ``from_dict`` rejecting keys
    the spec does not declare. Extra fields the class annotates itself come after the spec's."""
    def wrap(cls):
        own = dict(cls.__dict__.get("__annotations__", {}))
        ann = {}
        for p in spec:
            if p.required:
                raise TypeError(f"{cls.__name__}: parameter {p.name} needs a default to be a field")
            ann[p.key] = p.kind.__name__
            dflt = p.default
            setattr(cls, p.key, dataclasses.field(default_factory=lambda d=dflt: type(d)(d))
                    if isinstance(dflt, (list, dict)) else dflt)
        cls.__annotations__ = ann | {k: v for k, v in own.items() if k not in ann}
        user_post = cls.__dict__.get("__post_init__")

        def __post_init__(self):
            for p in spec:
                try:
                    object.__setattr__(self, p.key, p.convert(getattr(self, p.key)))
                except ParamError as e:
                    raise error(str(e).replace("parameter ~", what + " ")) from None
            if user_post is not None:
                user_post(self)

        cls.__post_init__ = __post_init__
        cls.SPEC = spec
        if "from_dict" not in cls.__dict__:
            cls.from_dict = classmethod(lambda c, d: _from_dict(c, d, error, what))
        return dataclass(frozen=frozen)(cls)
    return wrap


def _from_dict(cls, d, error, what):
    import difflib
    d = {str(k).replace("/", "_"): v for k, v in dict(d or {}).items()}
    declared = [p.key for p in cls.SPEC]
    bad = sorted(set(d) - set(declared))
    if bad:
        close = difflib.get_close_matches(bad[0], declared, n=1)
        raise error(f"unknown {what}(s): {', '.join(bad)}" + (f" (did you mean '{close[0]}'?)" if close else ""))
    return cls(**d)
