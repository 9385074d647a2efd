"""Command-line flags derived from a config dataclass, and the config built back from them.

:func:`add_config_arguments` gives a parser one ``--field-name`` flag per field of a dataclass
such as :class:`~seqreward.envs.nav.run.NavConfig`, typed by the field's hint and documented by
its entry in the class docstring's ``Attributes:`` section, plus ``--set FIELD=VALUE``.
:func:`config_from_args` parses every given value with :func:`parse_value` (bad input: one-line
:class:`~seqreward.errors.UsageError`) and builds the config. The flags write no defaults: a
field not given keeps the dataclass's own default, which the help shows. Within one command line
the last value given for a field wins (flag or ``--set``); dict fields add keys instead.

Not ``tyro`` (on PyPI, not installed): a new dependency (with rich, docstring-parser, typeguard)
that owns the whole parser, where ours mixes config flags into hand-written argparse
subcommands and reports bad input as one line; argparse and these ~400 lines do it.
"""

from __future__ import annotations

import argparse
import dataclasses
import difflib
import inspect
import re
import types
from collections.abc import Iterable, Mapping
from typing import Any, Literal, NamedTuple, TypeVar, Union, get_args, get_origin, get_type_hints

from seqreward.errors import UsageError
from seqreward.training.common import field_default

C = TypeVar("C")

_GIVEN = "_config_cli_given"  # namespace attribute: the _Entry list, in command-line order
_SPEC = "_config_cli_spec"  # namespace attribute (a parser default): the _Spec
_TRUE = ("true", "yes", "on", "1")
_FALSE = ("false", "no", "off", "0")
_NONE = ("none", "null")
_SCALARS = {  # hint: (description, plural, metavar)
    int: ("an int", "ints", "INT"),
    float: ("a float", "floats", "FLOAT"),
    str: ("a string", "strings", "TEXT"),
    bool: ("true or false", "booleans", "BOOL"),
}


class _Entry(NamedTuple):
    field: str | None  # None: a --set FIELD=VALUE whose text is the whole pair
    text: str
    source: str  # as the user wrote it, for error messages


class _Spec(NamedTuple):
    config_class: type
    excluded: frozenset[str]


def _optional(hint: Any) -> Any:
    """X of ``X | None``, else None; other unions are not supported."""
    if get_origin(hint) not in (Union, types.UnionType):
        return None
    rest = [arg for arg in get_args(hint) if arg is not type(None)]
    if len(rest) != 1 or len(get_args(hint)) != 2:
        raise TypeError(f"unsupported type hint {hint!r}: the only union is X | None")
    return rest[0]


def _describe(hint: Any, plural: bool = False) -> str:
    """What a value of ``hint`` looks like, for error messages; TypeError if unsupported."""
    origin, args = get_origin(hint), get_args(hint)
    if (inner := _optional(hint)) is not None:
        return f"{_describe(inner, plural)} or none"
    if hint is Any:
        return "values" if plural else "a value"
    if origin is Literal:
        return ("values among " if plural else "one of ") + ", ".join(map(str, args))
    if origin is list and len(args) == 1:
        if plural:
            return f"bracketed lists of {_describe(args[0], plural=True)}"
        return f"a comma-separated list of {_describe(args[0], plural=True)}"
    if origin is dict and len(args) == 2 and not plural:
        return f"KEY=VALUE pairs (comma-separated) with {_describe(args[1], plural=True)}"
    if hint in _SCALARS:
        return _SCALARS[hint][1 if plural else 0]
    raise TypeError(f"unsupported type hint {hint!r}")


def _metavar(hint: Any) -> str:
    if get_origin(hint) is list:
        return f"[{_metavar(get_args(hint)[0])}, ...]"
    if get_origin(hint) is dict:
        return "KEY=VALUE"
    return _SCALARS[hint][2] if hint in _SCALARS else "VALUE"


def _split(text: str) -> list[str]:
    """``text`` split at the commas outside brackets and quotes, each part stripped."""
    parts, depth, quote, start = [], 0, "", 0
    for i, char in enumerate(text):
        if quote:
            quote = "" if char == quote else quote
        elif char in "'\"":
            quote = char
        elif char in "[{":
            depth += 1
        elif char in "]}":
            depth -= 1
            if depth < 0:
                raise ValueError("unbalanced brackets")
        elif char == "," and depth == 0:
            parts.append(text[start:i].strip())
            start = i + 1
    if depth or quote:
        raise ValueError("unbalanced brackets or quotes")
    return [*parts, text[start:].strip()]


def _items(text: str, brackets: str, nested: bool) -> list[str]:
    """The comma-separated items of a list or dict, outer brackets optional."""
    text = text.strip()
    if text in ("", brackets):
        return []
    parts = _split(text)
    inner = parts[0][1:-1].strip()
    bracketed = len(parts) == 1 and parts[0][:1] == brackets[0] and parts[0][-1:] == brackets[1]
    if bracketed and (not nested or inner[:1] in ("[", "")):  # [[0, 1]] and [0, 1], not [0, 1]
        parts = _split(inner) if inner else []
    return [p[1:-1] if len(p) > 1 and p[0] == p[-1] and p[0] in "'\"" else p for p in parts]


def _int(text: str) -> int:
    try:
        return int(text)
    except ValueError:
        number = float(text)  # 2e6: an int written as a float
        if not number.is_integer() or abs(number) > 2**53:
            raise
        return int(number)


def _guess(text: str) -> Any:
    """An untyped value (``dict[str, Any]``): a list, int, float, true/false, else the text."""
    text = text.strip()
    if text.startswith("["):
        return _parse(text, list[Any])
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return {"true": True, "false": False}.get(text.lower(), text)


def _parse(text: str, hint: Any) -> Any:
    """``text`` as a ``hint`` value; ValueError if it is not one."""
    origin, args = get_origin(hint), get_args(hint)
    if (inner := _optional(hint)) is not None:
        return None if text.strip().lower() in _NONE else _parse(text, inner)
    if hint is Any:
        return _guess(text)
    if origin is Literal:
        for choice in args:
            if text.strip() == str(choice):
                return choice
        raise ValueError(text)
    if origin is list:
        nested = get_origin(args[0]) is list
        return [_parse(item, args[0]) for item in _items(text, "[]", nested)]
    if origin is dict:
        pairs = [item.partition("=") for item in _items(text, "{}", nested=False)]
        if any(not sep or not key.strip() for key, sep, _ in pairs):
            raise ValueError(text)
        return {_parse(k.strip(), args[0]): _parse(v.strip(), args[1]) for k, _, v in pairs}
    if hint is bool:
        word = text.strip().lower()
        if word not in (*_TRUE, *_FALSE):
            raise ValueError(text)
        return word in _TRUE
    if hint is int:
        return _int(text)
    if hint is float:
        return float(text)
    if hint is str:
        return text
    raise TypeError(f"unsupported type hint {hint!r}")


def parse_value(text: str, hint: Any, *, name: str = "value") -> Any:
    """``text`` as a value of type ``hint`` (both the flags and ``--set`` parse through it).

    int, float, str; bool (true/false, yes/no, on/off, 1/0); ``X | None`` (``none``);
    ``list[X]`` (``1,2`` or ``[1, 2]``; nested ``[[0, 0.1], [0.6, 0.02]]``); ``dict[K, V]``
    (``k=v,k2=v2``; ``Any`` values become ints, floats, true/false or stay text);
    ``Literal[...]`` (one of its values). Raises a one-line UsageError naming ``name`` and the
    expected type, e.g. ``ent_coef expects a float, got 'abc'``.
    """
    try:
        return _parse(text, hint)
    except ValueError:
        raise UsageError(f"{name} expects {_describe(hint)}, got {text!r}") from None


def parse_pairs(pairs: Iterable[str], *, name: str) -> dict[str, Any]:
    """``KEY=VALUE`` texts (a repeatable flag such as ``--reward-option``) as one dict, each
    value read as :func:`parse_value` reads a ``dict[str, Any]`` value (an int, float,
    true/false, a bracketed list, else the text); a UsageError names ``name``."""
    values: dict[str, Any] = {}
    for pair in pairs:
        values.update(parse_value(pair, dict[str, Any], name=name))
    return values


def _format(value: Any, top: bool = True) -> str:
    """``value`` as the text :func:`parse_value` reads back (the defaults shown in the help)."""
    if value is None:
        return "none"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, list):
        if top and value and not any(isinstance(v, list | dict) for v in value):
            return ",".join(_format(v, top=False) for v in value)
        return "[" + ", ".join(_format(v, top=False) for v in value) + "]"
    if isinstance(value, dict):
        text = ",".join(f"{k}={_format(v, top=False)}" for k, v in value.items())
        return text if top and text else "{" + text + "}"
    return str(value)


def _plain(text: str) -> str:
    """Docstring text without reST markup, on one line."""
    text = re.sub(r":\w+:`~?([^`<]*?)\s*(?:<[^>]*>)?`", lambda m: m[1].split(".")[-1], text)
    return " ".join(text.replace("``", "").split())


def field_docs(config_class: type) -> dict[str, str]:
    """Each field's text in the class docstring's ``Attributes:`` section (reST markup removed).

    An entry may name several fields (``learning_rate, batch_size: SAC settings.``); its names
    and text may continue over more-indented lines.
    """
    lines = inspect.cleandoc(config_class.__doc__ or "").splitlines()
    starts = [i for i, line in enumerate(lines) if line.strip() == "Attributes:"]
    if not starts:
        return {}
    base = len(lines[starts[0]]) - len(lines[starts[0]].lstrip())
    entries: list[list[str]] = []
    indent = None
    for line in lines[starts[0] + 1 :]:
        if not line.strip():
            continue
        depth = len(line) - len(line.lstrip())
        if depth <= base:
            break
        indent = depth if indent is None else indent
        if depth == indent:
            entries.append([])
        entries[-1].append(line.strip())
    docs = {}
    for entry in entries:
        match = re.match(r"(\w+(?:\s*,\s*\w+)*)\s*(?:\([^)]*\))?\s*:\s(.*)", " ".join(entry))
        if match:
            docs |= {name.strip(): _plain(match[2]) for name in match[1].split(",")}
    return docs


def _record(namespace: argparse.Namespace, entry: _Entry) -> None:
    if getattr(namespace, _GIVEN, None) is None:  # created here: a default list would be shared
        setattr(namespace, _GIVEN, [])
    getattr(namespace, _GIVEN).append(entry)


class _FieldAction(argparse.Action):
    """Records the flag's text; :func:`config_from_args` parses it."""

    def __call__(self, parser, namespace, values, option_string=None):
        tokens = values if isinstance(values, list) else [values]
        source = " ".join([str(option_string), *tokens])
        _record(namespace, _Entry(self.dest, ",".join(tokens), source))


class _BoolAction(argparse.BooleanOptionalAction):
    """``--flag`` / ``--no-flag``, recorded as ``true`` / ``false``."""

    def __call__(self, parser, namespace, values, option_string=None):
        if option_string in self.option_strings:
            text = "false" if str(option_string).startswith("--no-") else "true"
            _record(namespace, _Entry(self.dest, text, str(option_string)))


class _SetAction(argparse.Action):
    def __call__(self, parser, namespace, values, option_string=None):
        _record(namespace, _Entry(None, str(values), f"{option_string} {values}"))


def _fields(config_class: type) -> dict[str, tuple[dataclasses.Field, Any]]:
    """The init fields of a dataclass with their resolved type hints."""
    if not (isinstance(config_class, type) and dataclasses.is_dataclass(config_class)):
        raise TypeError(f"{config_class!r} is not a dataclass")
    hints = get_type_hints(config_class)
    return {f.name: (f, hints[f.name]) for f in dataclasses.fields(config_class) if f.init}


def add_config_arguments(
    parser: argparse.ArgumentParser,
    config_class: type,
    *,
    exclude: Iterable[str] = (),
    group_title: str | None = None,
) -> None:
    """Add a ``--field-name`` flag for each field of ``config_class`` and ``--set FIELD=VALUE``.

    Flags write nothing unless given (the dataclass default applies; the help shows it). bool
    fields get ``--flag/--no-flag``, lists take several values or one comma list, dicts take
    ``KEY=VALUE`` and repeat. ``exclude``: fields with no flag that ``--set`` refuses too (the
    command sets them). Unsupported type hints raise TypeError here, when the parser is built.
    One config class per parser; :func:`config_from_args` builds it.
    """
    fields = _fields(config_class)
    excluded = frozenset(exclude)
    if unknown := excluded - set(fields):
        raise ValueError(f"exclude names no field of {config_class.__name__}: {sorted(unknown)}")
    docs = field_docs(config_class)
    group = parser.add_argument_group(group_title) if group_title else parser
    for name, (field, hint) in fields.items():
        _describe(hint)  # unsupported hints fail now
        if name in excluded:
            continue
        default = field_default(field)
        shown = "required" if default is dataclasses.MISSING else f"default: {_format(default)}"
        text = docs.get(name, "")
        if name == "reward" and hasattr(config_class, "valid_rewards"):
            text += f" One of: {', '.join(config_class.valid_rewards())}."
        if not re.search(r"\(default[^()]*\)\.?$", text):  # a doc ending in its default: once
            text = f"{text} ({shown})".strip()
        options: dict[str, Any] = {"dest": name, "default": argparse.SUPPRESS}
        options["help"] = text.replace("%", "%%")
        flag = "--" + name.replace("_", "-")
        if hint is bool:
            group.add_argument(flag, action=_BoolAction, **options)
            continue
        inner = _optional(hint) or hint
        item = get_args(inner)[0] if get_origin(inner) is list else None
        if get_origin(inner) is Literal:
            options["choices"] = [str(c) for c in get_args(inner)] + ["none"] * (inner != hint)
        else:
            if item in _SCALARS or get_origin(item) is Literal:  # --sizes 1 2 (or 1,2)
                options["nargs"] = "+"
            options["metavar"] = _metavar(item if "nargs" in options else inner)
            options["metavar"] += "|none" * (inner is not hint)
        group.add_argument(flag, action=_FieldAction, **options)
    group.add_argument(
        "--set",
        action=_SetAction,
        metavar="FIELD=VALUE",
        default=argparse.SUPPRESS,
        help=f"set any {config_class.__name__} field by name, VALUE written as for its flag "
        "(lists 1,2 or [[0, 0.1], [0.6, 0.02]], dicts k=v,k2=v2, none); repeatable",
    )
    parser.set_defaults(**{_SPEC: _Spec(config_class, excluded)})


def given_fields(
    config_class: type, args: argparse.Namespace, *, fixed: Mapping[str, Any] | None = None
) -> dict[str, Any]:
    """The fields set on the command line (flags and ``--set``), each value parsed by its type.

    Raises a one-line UsageError for a bad value, an unknown ``--set`` field (naming close
    matches), or a field the command excludes or fixes (``fixed``).
    """
    spec = getattr(args, _SPEC, None)
    if spec is None or spec.config_class is not config_class:
        raise TypeError(f"args come from no parser given add_config_arguments({config_class!r})")
    fields = _fields(config_class)
    settable = [name for name in fields if name not in spec.excluded and name not in (fixed or {})]
    values: dict[str, Any] = {}
    for entry in getattr(args, _GIVEN, None) or []:
        name, text = entry.field, entry.text
        if name is None:
            key, sep, text = entry.text.partition("=")
            if not sep:
                raise UsageError(f"--set expects FIELD=VALUE, got {entry.text!r}")
            name = key.strip().replace("-", "_")
        if name not in settable:
            if name in fields:
                raise UsageError(f"{entry.source}: this command sets {name} itself")
            close = difflib.get_close_matches(name, settable, n=3)
            hint = (
                f"did you mean {', '.join(close)}?" if close else f"fields: {', '.join(settable)}"
            )
            raise UsageError(f"{entry.source}: {config_class.__name__} has no field {name}; {hint}")
        try:
            value = parse_value(text, fields[name][1], name=name)
        except UsageError as error:
            raise UsageError(f"{entry.source}: {error}") from None
        if isinstance(value, dict) and isinstance(values.get(name), dict):
            value = {**values[name], **value}
        values[name] = value
    return values


def config_from_args(
    config_class: type[C],
    args: argparse.Namespace,
    *,
    defaults: Mapping[str, Any] | None = None,
    fixed: Mapping[str, Any] | None = None,
) -> C:
    """The config of a namespace parsed by a parser given :func:`add_config_arguments`.

    Each field is, by precedence: ``fixed`` (the command's own values; the command line may not
    set them), the command line, ``defaults`` (e.g. a preset), the dataclass default; a dict the
    command line gives is merged over the default's dict. Every given
    value is parsed before the config is built; bad input (a value, a field name, a missing
    required field, the dataclass's own ``__post_init__`` check) is a one-line UsageError.
    """
    given = given_fields(config_class, args, fixed=fixed)
    fields = _fields(config_class)
    for extra in (defaults or {}, fixed or {}):
        if unknown := set(extra) - set(fields):
            raise ValueError(f"no field of {config_class.__name__}: {sorted(unknown)}")
    values = {**(defaults or {}), **given, **(fixed or {})}
    for name, value in given.items():  # a given dict adds to a default one, key by key
        if isinstance(value, dict) and isinstance((defaults or {}).get(name), dict):
            values[name] = {**defaults[name], **value}
    for name, (field, _) in fields.items():
        if name not in values and field_default(field) is dataclasses.MISSING:
            raise UsageError(f"--{name.replace('_', '-')} is required")
    try:
        return config_class(**values)
    except UsageError:
        raise
    except ValueError as error:
        raise UsageError(str(error)) from error
