"""One strict loader for every TOML input: scenarios, the Zhang configuration, sweeps.

A section of a file is read into a frozen dataclass whose fields declare the
valid keys: the field's type annotation says what a value must be (a number,
an integer, a string, a pair of numbers, a 2 x 6 matrix, optionally absent)
and its metadata gives the unit, a one-line description, the allowed choices
and a range check. Unknown sections or keys, wrong types and out-of-range
values raise :class:`~scarapid.errors.ParameterError` naming the key, before
anything is computed.

Overrides use the syntax of ``--set SECTION.KEY=VALUE`` (the value in TOML
syntax, a bare word read as a string); ``KEY[i]`` and ``KEY[i][j]`` address one
entry of a list or matrix.
"""

from __future__ import annotations

import copy
import dataclasses
import functools
import math
import numbers
import os
import re
import stat
import tomllib
import types
import typing
from collections.abc import Callable, Iterator, Mapping
from os import PathLike
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeAlias, TypeVar, overload

from scarapid._typing import JSONDict
from scarapid.errors import ParameterError

if TYPE_CHECKING:
    from _typeshed import DataclassInstance

    # a range check of a key: the converted value (a number, a string, a tuple of them) -> None or a message
    Check: TypeAlias = Callable[[Any], str | None]

#: a pair of numbers (x, y of a planar point, a range lo, hi)
Pair = tuple[float, float]
#: a pair of signs (+1 or -1)
Signs = tuple[int, int]
#: numbers, one per joint of the arm (checked against its joint count by the scenario); spelt with
#: ``typing.Tuple`` so that the per-joint keys are told apart from other lists of numbers by their type
Joints = typing.Tuple[float, ...]  # noqa: UP006
#: signs (+1 or -1), one per joint
JointSigns = typing.Tuple[int, ...]  # noqa: UP006
#: an n x 3n matrix (rows = joints), as a TOML list of n lists of 3n numbers
JointMatrix = typing.Tuple[tuple[float, ...], ...]  # noqa: UP006
#: a 2 x 6 matrix (rows = joints), as a TOML list of two lists of six numbers
Matrix26 = tuple[tuple[float, float, float, float, float, float], tuple[float, float, float, float, float, float]]
#: a TOML table of numbers by name, ``{m1 = 0.1, ...}``, held as (name, number) pairs in the table's order
NamedNumbers = tuple[tuple[str, float], ...]
#: a TOML table of pairs by name, ``{L1 = [0.4, 0.5], ...}``, held as (name, pair) pairs in the table's order
NamedPairs = tuple[tuple[str, Pair], ...]

_MISSING = dataclasses.MISSING

_T = TypeVar("_T")
_Section = TypeVar("_Section", bound="DataclassInstance")


@overload
def key(
    default: _T, *, unit: str = "", doc: str = "", choices: tuple[object, ...] | None = None, check: Check | None = None
) -> _T: ...


@overload
def key(
    *, unit: str = "", doc: str = "", choices: tuple[object, ...] | None = None, check: Check | None = None
) -> Any: ...


def key(
    default: object = _MISSING,
    *,
    unit: str = "",
    doc: str = "",
    choices: tuple[object, ...] | None = None,
    check: Check | None = None,
) -> Any:
    """A dataclass field that is a TOML key: its default, unit, description, choices and range check.

    Parameters
    ----------
    default : object, optional
        The value when the key is absent (no default: the key is required).
    unit : str
        SI unit of the value (shown in errors and in the documentation).
    doc : str
        One line saying what the key means.
    choices : tuple, optional
        The allowed values (for strings).
    check : callable, optional
        ``check(value) -> None or message``: a range check on the converted value.
    """
    meta = {"unit": unit, "doc": doc, "choices": choices, "check": check}
    return dataclasses.field(default=default, metadata=meta)


# ---- range checks ---------------------------------------------------------------
def positive(v: object) -> str | None:
    """Every entry > 0.

    Parameters
    ----------
    v : number or list of numbers
        The value to check.
    """
    return None if all(x > 0 for x in _flat(v)) else "must be > 0"


def nonnegative(v: object) -> str | None:
    """Every entry >= 0.

    Parameters
    ----------
    v : number or list of numbers
        The value to check.
    """
    return None if all(x >= 0 for x in _flat(v)) else "must be >= 0"


def signs(v: object) -> str | None:
    """Every entry +1 or -1.

    Parameters
    ----------
    v : list of numbers
        The value to check.
    """
    return None if all(x in (1, -1) for x in _flat(v)) else "must be +1 or -1"


def at_least(lo: float) -> Callable[[object], str | None]:
    """Every entry >= lo."""
    return lambda v: None if all(x >= lo for x in _flat(v)) else f"must be >= {lo:g}"


def seed_problem(n: int, bits: int) -> str | None:
    """What is wrong with the integer ``n`` as a seed in [0, 2**bits), or None: the one wording of a seed's range.

    Parameters
    ----------
    n : int
        The seed, compared as an integer (not through a float).
    bits : int
        The generator's key space: 0 <= seed < 2**bits.
    """
    rule = f"(a seed is an integer with 0 <= seed < 2**{bits})"
    if n < 0:
        return f"must be >= 0 {rule}"
    if n >= 2**bits:
        return f"must be < 2**{bits} {rule}"
    return None


def seed_below(bits: int) -> Callable[[object], str | None]:
    """An integer seed in [0, 2**bits) (a generator's key space); checked as an integer, not a float."""
    def check(v: object) -> str | None:
        return next((p for x in _flat(v) if (p := seed_problem(x, bits))), None)

    return check


def _flat(v: object) -> Iterator[Any]:  # the leaves of a TOML value: numbers, or anything a file holds
    if isinstance(v, tuple | list):
        for x in v:
            yield from _flat(x)
    else:
        yield v


# ---- value conversion --------------------------------------------------------------
def _describe(hint: object) -> str:
    if typing.get_origin(hint) in (typing.Union, types.UnionType):
        (inner,) = [a for a in typing.get_args(hint) if a is not type(None)]
        return _describe(inner)
    if hint is float:
        return "a number"
    if hint is int:
        return "an integer"
    if hint is str:
        return "a string"
    if hint is bool:
        return "true or false"
    if hint in (Pair, Signs):
        return "a list of 2 numbers"
    if hint is Joints or hint is JointSigns:
        return "a list of numbers, one per joint"
    if hint is JointMatrix:
        return "an n x 3n matrix (a list of n lists of 3n numbers, n joints)"
    if hint == tuple[Pair, ...]:
        return "a list of pairs of numbers"
    if hint is Matrix26:
        return "a 2 x 6 matrix (a list of two lists of six numbers)"
    if _named(hint) is not None:
        return "a table of numbers by name" if _named(hint) is float else "a table of [lo, hi] pairs by name"
    if typing.get_origin(hint) is tuple and typing.get_args(hint)[1:] == (Ellipsis,):
        return f"a list of {_describe(typing.get_args(hint)[0]).removeprefix('a ').removeprefix('an ')}s"
    return str(hint)


@functools.cache
def _named(hint: object) -> object | None:
    """The value type of a table-by-name key (:data:`NamedNumbers`, :data:`NamedPairs`), else None."""
    if typing.get_origin(hint) in (typing.Union, types.UnionType):
        inner = [a for a in typing.get_args(hint) if a is not type(None)]
        return _named(inner[0]) if len(inner) == 1 else None
    args = typing.get_args(hint)
    if typing.get_origin(hint) is tuple and len(args) == 2 and args[1] is Ellipsis:
        item = typing.get_args(args[0])
        if typing.get_origin(args[0]) is tuple and len(item) == 2 and item[0] is str:
            value: object = item[1]
            return value
    return None


def _number(v: object, where: str, integer: bool = False) -> float:
    """A TOML or Python number (numpy scalars included) as a float, or an int for an integer key."""
    if type(v) is float and not integer:  # the common case, without the abstract number classes
        if not math.isfinite(v):
            raise ParameterError(f"{where} must be finite, got {v}")
        return v
    if isinstance(v, bool) or not isinstance(v, numbers.Real):
        raise ParameterError(f"{where} must be {'an integer' if integer else 'a number'}, got {v!r}")
    if isinstance(v, numbers.Integral):  # compared as an integer: 2**63 - 1 is not rounded to a float first
        if integer:
            return int(v)
        try:
            return float(v)
        except OverflowError:
            raise ParameterError(f"{where} must be finite, got an integer of {int(v).bit_length()} bits") from None
    x = float(v)
    if not math.isfinite(x):
        raise ParameterError(f"{where} must be finite, got {x}")
    if integer:
        if not x.is_integer():
            raise ParameterError(f"{where} must be an integer, got {v!r}")
        return int(x)
    return x


#: the annotations of an optional number
_FLOAT_OR_NONE = (float | None, typing.Optional[float])  # noqa: UP045 - both spellings


def convert(hint: object, value: object, where: str) -> Any:  # a TOML value of the type ``hint`` says
    """``value`` (from TOML or Python) as the type ``hint``, or ParameterError naming ``where``."""
    if type(value) is float and (hint is float or hint in _FLOAT_OR_NONE):  # the common case, without introspection
        return _number(value, where)
    args = typing.get_args(hint)
    if typing.get_origin(hint) in (typing.Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        (inner,) = [a for a in args if a is not type(None)]
        return convert(inner, value, where)
    if hint is float or hint is int:
        return _number(value, where, integer=hint is int)
    if hint is str:
        if not isinstance(value, str):
            raise ParameterError(f"{where} must be a string, got {value!r}")
        return value
    if hint is bool:
        if not isinstance(value, bool):
            raise ParameterError(f"{where} must be true or false, got {value!r}")
        return value
    if hint is typing.Any:  # any TOML value; its consumer validates it
        return value
    item = _named(hint)
    if item is not None:  # a table by name: (name, value) pairs in the table's order
        if not isinstance(value, Mapping):
            raise ParameterError(f"{where} must be {_describe(hint)}, e.g. {{name = value}}, got {value!r}")
        out = []
        for name, v in value.items():
            if not isinstance(name, str):
                raise ParameterError(f"{where}: the names must be strings, got {name!r}")
            out.append((name, convert(item, v, f"{where}.{name}")))
        return tuple(out)
    if typing.get_origin(hint) is tuple:
        if hasattr(value, "dtype") and hasattr(value, "tolist"):  # numpy arrays from run_batch variations
            if value.dtype.kind not in "iuf":
                raise ParameterError(f"{where} must be {_describe(hint)}, got an array of dtype {value.dtype}")
            value = value.tolist()
        if not isinstance(value, list | tuple):
            raise ParameterError(f"{where} must be {_describe(hint)}, got {value!r}")
        if len(args) == 2 and args[1] is Ellipsis:  # a list of any length
            return tuple(convert(args[0], v, f"{where}[{i}]") for i, v in enumerate(value))
        if len(value) != len(args):
            raise ParameterError(f"{where} must be {_describe(hint)}: needs {len(args)} entries, got {len(value)}")
        return tuple(convert(a, v, f"{where}[{i}]") for i, (a, v) in enumerate(zip(args, value)))
    raise TypeError(f"unsupported key type {hint!r}")  # pragma: no cover - a declaration error


@functools.cache
def fields_of(cls: type[DataclassInstance]) -> dict[str, tuple[object, dataclasses.Field[Any]]]:
    """TOML keys of a section class: name -> (type, field)."""
    hints = typing.get_type_hints(cls)
    return {f.name: (hints[f.name], f) for f in dataclasses.fields(cls) if not f.name.startswith("_")}


def build(cls: type[_Section], table: object, where: str, *, skip: tuple[str, ...] = (), what: str = "key") -> _Section:
    """An instance of the section class ``cls`` from ``table``, strictly.

    Parameters
    ----------
    cls : type
        A frozen dataclass whose fields are made with :func:`key`.
    table : mapping
        The section's keys and values.
    where : str
        The section's name for messages, e.g. ``"[controller] (kind = 'pid')"``.
    skip : tuple of str
        Keys of ``table`` handled by the caller (e.g. ``kind``).
    what : str
        What a key is called in messages ("key", "config key").
    """
    if not isinstance(table, Mapping):
        raise ParameterError(f"{where} must be a table, got {table!r}")
    spec = fields_of(cls)
    unknown = [k for k in table if k not in spec and k not in skip]
    if unknown:
        raise ParameterError(f"{where}: unknown {what} {unknown[0]!r}; valid: {', '.join(sorted(spec)) or '(none)'}")
    values: dict[str, object] = {}
    for name, (hint, f) in spec.items():
        if name not in table:
            if f.default is _MISSING:
                raise ParameterError(f"{where}: missing {what} {name!r} ({f.metadata.get('doc', '')})")
            continue
        values[name] = value_of(hint, f, table[name], f"{where} {name}")
    return cls(**values)


def value_of(hint: object, f: dataclasses.Field[Any], raw: object, label: str) -> Any:  # of the key's type
    """One key's value from TOML or Python: converted to its type, its choices and range checked.

    Parameters
    ----------
    hint : type
        The key's type annotation (:func:`fields_of`).
    f : dataclasses.Field
        The key's field (its metadata: choices, range check, unit).
    raw : object
        The value given.
    label : str
        The key for messages, e.g. ``"[payload] mass_kg"``.
    """
    v = convert(hint, raw, label)
    meta = f.metadata
    if v is not None and meta.get("choices") and v not in meta["choices"]:
        raise ParameterError(f"{label} must be one of {meta['choices']}, got {v!r}")
    if v is not None and meta.get("check"):
        problem = meta["check"](v)
        if problem:
            unit = f" {meta['unit']}" if meta.get("unit") else ""
            raise ParameterError(f"{label} {problem}{unit}, got {_show(v)}")
    return v


def _show(v: object) -> str:
    return repr(list(v)) if isinstance(v, tuple) else repr(v)


def to_table(obj: DataclassInstance) -> JSONDict:
    """The TOML table of a section instance (absent optional keys omitted).

    Parameters
    ----------
    obj : dataclass instance
        A section of a configuration or scenario.
    """
    out: JSONDict = {}
    for name, (hint, _) in fields_of(type(obj)).items():
        v = getattr(obj, name)
        if v is not None:
            out[name] = {k: _plain(x) for k, x in v} if _named(hint) is not None else _plain(v)
    return out


@overload
def _plain(v: tuple[object, ...]) -> list[object]: ...


@overload
def _plain(v: object) -> object: ...


def _plain(v: object) -> object:
    if isinstance(v, tuple):
        return [_plain(x) for x in v]
    return v


# ---- files and overrides -------------------------------------------------------------
#: the largest TOML file the loader reads, bytes (a scenario or sweep file is a few kB)
MAX_FILE_BYTES = 1 << 20


def read_toml(path: str | PathLike[str]) -> JSONDict:
    """The TOML file at ``path`` as a dict; ParameterError for a missing, unreadable or invalid file.

    Only a regular file of at most :data:`MAX_FILE_BYTES` is read (not a device, a FIFO or a
    directory); a UTF-8 byte-order mark is allowed.
    """
    p = Path(path)
    try:
        st = os.stat(p)  # before opening: opening a FIFO would wait for a writer
    except FileNotFoundError:
        raise ParameterError(f"file {p} does not exist") from None
    except OSError as exc:
        raise ParameterError(f"file {p} cannot be read: {exc.strerror}") from None
    if stat.S_ISDIR(st.st_mode):
        raise ParameterError(f"{p} is a directory, not a TOML file")
    if not stat.S_ISREG(st.st_mode):
        raise ParameterError(f"{p} is not a regular file (a device, FIFO or socket), not a TOML file")
    try:
        with open(p, "rb") as f:
            raw = f.read(MAX_FILE_BYTES + 1)
    except OSError as exc:
        raise ParameterError(f"file {p} cannot be read: {exc.strerror}") from None
    return parse_toml(raw, f"file {p}")


def parse_toml(raw: bytes, what: str) -> JSONDict:
    """TOML bytes (at most :data:`MAX_FILE_BYTES`, UTF-8 with an optional BOM) as a dict, strictly.

    Parameters
    ----------
    raw : bytes
        The document, e.g. a packaged resource's ``read_bytes()``.
    what : str
        What the bytes are, for messages (``"file scenario.toml"``).
    """
    if len(raw) > MAX_FILE_BYTES:
        raise ParameterError(f"{what} is larger than {MAX_FILE_BYTES} bytes; a TOML input is a few kB")
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise ParameterError(f"{what} is not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"{what} is not valid TOML: {exc}") from None
    except RecursionError:
        raise ParameterError(f"{what} nests arrays or tables too deeply") from None


_PATH = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)\.([A-Za-z_][A-Za-z0-9_]*)((?:\[\d+\])*)$")


def parse_path(text: str) -> tuple[str, str, tuple[int, ...]]:
    """``"section.key[i][j]"`` -> (section, key, (i, j)).

    Parameters
    ----------
    text : str
        The address, e.g. ``"controller.K[0][1]"``.
    """
    m = _PATH.match(text.strip())
    if not m:
        raise ParameterError(f"expected SECTION.KEY or SECTION.KEY[i], got {text!r}")
    index = tuple(int(i) for i in re.findall(r"\[(\d+)\]", m.group(3)))
    return m.group(1), m.group(2), index


class _Remove:
    """The value of an override that removes its key (``--set section.key=``)."""

    def __repr__(self) -> str:
        return "REMOVE"


#: an override value that removes the key from its section, so that a default or another key applies
REMOVE: Any = _Remove()


def parse_assignment(text: str, *, allow_remove: bool = False) -> tuple[str, object]:
    """``"section.key=value"`` (value in TOML syntax) -> ("section.key", value).

    Parameters
    ----------
    text : str
        The assignment, e.g. ``"payload.mass_kg=3.0"``.
    allow_remove : bool
        An empty value (``"reference.t_b_s="``) gives :data:`REMOVE`, which :func:`apply` reads as
        "remove the key"; otherwise it is the empty string.
    """
    if "=" not in text:
        raise ParameterError(f"--set needs SECTION.KEY=VALUE, got {text!r}")
    lhs, rhs = text.split("=", 1)
    section, name, index = parse_path(lhs)
    rhs = rhs.strip()
    if not rhs and allow_remove:
        if index:
            raise ParameterError(f"--set {lhs.strip()}= removes a key; it cannot remove one entry of a list")
        return lhs.strip(), REMOVE
    try:
        value = tomllib.loads(f"v = {rhs}")["v"]
    except tomllib.TOMLDecodeError:
        value = rhs  # a bare word is a string
    except RecursionError:
        raise ParameterError(f"--set {lhs.strip()}: the value nests arrays too deeply") from None
    return lhs.strip(), value


def apply(document: Mapping[str, Any], overrides: Mapping[str, object], source: str = "override") -> JSONDict:
    """A deep copy of ``document`` with ``overrides`` applied.

    ``overrides`` maps ``"section.key"`` (or ``"section.key[i]"``) to values,
    or a section name to a table of keys. Setting ``kind`` of a section
    replaces the section (keys of another kind do not carry over); the value :data:`REMOVE`
    removes the key.

    Parameters
    ----------
    source : str
        Where the overrides come from, for error messages.
    """
    doc = copy.deepcopy(dict(document))
    items: list[tuple[str, object]] = []
    for k, v in overrides.items():
        if "." not in k and isinstance(v, Mapping):
            items += [(f"{k}.{kk}", vv) for kk, vv in v.items()]
        else:
            items.append((k, v))
    kinds = {p: v for p, v in items if p.endswith(".kind")}
    for path, v in kinds.items():
        section = path.split(".", 1)[0]
        if doc.get(section, {}).get("kind") != v:
            doc[section] = {"kind": v}
    for path, v in items:
        section, name, index = parse_path(path)
        table = doc.setdefault(section, {})
        if not isinstance(table, dict):
            raise ParameterError(f"{source}: [{section}] is not a table")
        if v is REMOVE:
            table.pop(name, None)
            continue
        if not index:
            table[name] = v
            continue
        if name not in table:
            raise ParameterError(f"{source}: {path}: [{section}] {name} has no value to index")
        target = table[name] = copy.deepcopy(table[name])
        for depth, i in enumerate(index):
            if not isinstance(target, list) or not 0 <= i < len(target):
                raise ParameterError(f"{source}: {path}: index {i} is out of range")
            if depth == len(index) - 1:
                target[i] = v
            else:
                target = target[i]
    return doc
