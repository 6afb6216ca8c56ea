"""``ethogram describe NAME``: what an installed component is and what it takes.

``ethogram plugins`` says which names are installed; a spec author then needs, for one name,
what pydoc or the source used to be the only place for: its kind and distribution, its
docstring, and every parameter with its type, default, unit and allowed values — and, for the
components that are TOML files (arenas, robot and experiment specs), the file itself.

Everything is read from what the component already declares, so that the description cannot
drift from what specs are checked against: the parameters are :func:`ethogram.params.parameters`
(the same list ``validate`` checks a spec's table against), allowed values come from
``Literal`` annotations and attrs validators (``in_``, ``gt``/``ge``/``lt``/``le``, nested in
``and_``, ``optional`` and ``deep_iterable``), and the unit from the field's metadata
(``attrs.field(metadata={"unit": "s"})``, the convention of :data:`UNIT`). A name registered
under several kinds (a body and a robot spec may share one) is described once per kind,
unless ``--kind`` picks one.
"""

from __future__ import annotations

import argparse
import enum
import inspect
import json
import typing
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import attrs

from ethogram.cli import command
from ethogram.errors import UserError, suggest
from ethogram.params import UNIT, describe_type, parameters
from ethogram.registry import KINDS

if TYPE_CHECKING:
    from ethogram.plugins import PluginManager

__all__ = ["describe", "allowed_values", "format_description"]

#: characters of a default shown in the text table (``--json`` gives it whole)
DEFAULT_WIDTH = 40

#: kinds whose components are TOML files: their description includes the text
FILE_KINDS = ("arena", "robot", "experiment")


def describe(pm: PluginManager, name: str, kind: str | None = None) -> list[dict[str, Any]]:
    """Plain-data descriptions of every component registered as ``name`` (of ``kind``).

    Raises:
        UserError: no such component; the message suggests the closest installed name.
    """
    if kind is not None and kind not in KINDS:
        close = suggest(kind, KINDS)
        raise UserError(f"--kind {kind!r}: not a component kind; "
                        + (f"did you mean {close!r}? " if close else "")
                        + f"kinds: {', '.join(KINDS)}")
    kinds = KINDS if kind is None else (kind,)
    found = [_describe_entry(pm, k, name) for k in kinds if name in pm.registry(k)]
    if found:
        return found
    names = {n: k for k in kinds for n in pm.registry(k)}
    close = suggest(name, names)
    what = f"{kind} " if kind else "component "
    hint = f"did you mean {close!r} ({names[close]})? " if close else ""
    raise UserError(f"unknown {what}{name!r}; {hint}'ethogram plugins' lists every installed "
                    f"name")


def _describe_entry(pm: PluginManager, kind: str, name: str) -> dict[str, Any]:
    entry = pm.registry(kind).entry(name)
    info = pm.infos.get(entry.plugin)
    component = entry.component
    out: dict[str, Any] = {
        "name": name, "kind": kind, "plugin": entry.plugin,
        "distribution": entry.distribution,
        "version": info.version if info is not None else None,
    }
    if kind in FILE_KINDS:
        path = Path(component)
        out["path"] = str(path)
        out["text"] = path.read_text(encoding="utf-8")
        return out
    out["object"] = f"{getattr(component, '__module__', '?')}.{component.__qualname__}"
    out["doc"] = inspect.getdoc(component) or ""
    out["attributes"] = _class_attributes(component, kind)
    out["parameters"] = [_describe_parameter(component, p) for p in
                         parameters(component).values() if p.name != "**"]
    out["open_ended"] = "**" in parameters(component)
    return out


def _class_attributes(component: Any, kind: str) -> dict[str, Any]:
    """What a behavior's class declares besides its parameters (symbol, kind...)."""
    if kind != "behavior":
        return {}
    attributes = {"symbol": component.symbol, "behavior_kind": str(component.kind)}
    for attr in ("task", "observes"):
        value = getattr(component, attr, None)
        if value not in (None, (), ""):
            attributes[attr] = _plain(value)
    return attributes


def _describe_parameter(component: Any, p: Any) -> dict[str, Any]:
    field = _attrs_field(component, p.name)
    unit = _unit(component, p.name)
    allowed = allowed_values(p.annotation, field.validator if field is not None else None)
    default = p.default
    factory = getattr(field, "default", None)
    if isinstance(factory, attrs.Factory) and not factory.takes_self:  # type: ignore[arg-type]
        default = factory.factory()  # e.g. attrs.field(factory=dict): shown as {}
    return {
        "name": p.name,
        "type": describe_type(p.annotation),
        "required": p.required,
        "default": None if p.required else _plain(default),
        "unit": unit,
        "allowed": allowed,
    }


def _unit(component: Any, alias: str) -> str | None:
    """The field's unit, or the unit of the field it redefines in a base class (a subclass
    that only changes a default keeps its base's unit)."""
    for cls in getattr(component, "__mro__", (component,)):
        field = _attrs_field(cls, alias)
        if field is not None and field.metadata.get(UNIT):
            return str(field.metadata[UNIT])
    return None


def _attrs_field(component: Any, alias: str) -> attrs.Attribute | None:
    if not (isinstance(component, type) and attrs.has(component)):
        return None
    return next((f for f in attrs.fields(component) if f.init and f.alias == alias), None)


def allowed_values(annotation: Any, validator: Any = None) -> list[str]:
    """The constraints on a parameter's value, in words: ``'left' or 'right'``, ``> 0``..."""
    found: list[str] = []
    literal = _literal(annotation)
    if literal:
        found.append("one of " + ", ".join(repr(v) for v in literal))
    found.extend(_validator_words(validator))
    return list(dict.fromkeys(found))


def _literal(annotation: Any) -> tuple[Any, ...]:
    origin = typing.get_origin(annotation)
    if origin is typing.Literal:
        return typing.get_args(annotation)
    if origin is not None:
        for arg in typing.get_args(annotation):
            values = _literal(arg)
            if values:
                return values
    return ()


def _validator_words(validator: Any) -> list[str]:
    """attrs validators' constraints, read from their (public) attributes."""
    if validator is None:
        return []
    inner = getattr(validator, "_validators", None)  # attrs.validators.and_ / a list
    if isinstance(validator, list | tuple):
        inner = validator
    if inner is not None:
        return [w for v in inner for w in _validator_words(v)]
    if hasattr(validator, "options"):  # in_
        return ["one of " + ", ".join(repr(o) for o in validator.options)]
    if hasattr(validator, "bound") and hasattr(validator, "compare_op"):  # gt, ge, lt, le
        return [f"{validator.compare_op} {validator.bound!r}"]
    if hasattr(validator, "member_validator"):  # deep_iterable
        return [f"each {w}" for w in _validator_words(validator.member_validator)]
    if hasattr(validator, "validator"):  # optional
        return _validator_words(validator.validator)
    return []


def _plain(value: Any) -> Any:
    """``value`` as JSON data (a default may be a tuple, an enum, a path, a class...)."""
    if value is None or isinstance(value, bool | int | float | str):
        return value
    if isinstance(value, enum.Enum):
        return _plain(value.value)
    if isinstance(value, Path):
        return str(value)
    if isinstance(value, list | tuple | set | frozenset):
        return [_plain(v) for v in value]
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    return repr(value)


# --- text -------------------------------------------------------------------------------------


def format_description(d: Mapping[str, Any]) -> str:
    """The text ``ethogram describe`` prints for one description."""
    source = d["distribution"] or "registered in code"
    if d.get("version"):
        source += f" {d['version']}"
    lines = [f"{d['name']} — {d['kind']}, from plugin {d['plugin']!r} ({source})"]
    if d["kind"] in FILE_KINDS:
        lines += [f"file: {d['path']}", "", d["text"].rstrip()]
        return "\n".join(lines)
    attributes = d.get("attributes") or {}
    if attributes:
        lines.append(", ".join(f"{k.replace('_', ' ')}: {v}" for k, v in attributes.items()))
    lines.append(f"object: {d['object']}")
    if d["doc"]:
        lines += ["", d["doc"].rstrip()]
    lines.append("")
    params = d["parameters"]
    if not params:
        lines.append("parameters: none" + (" declared (takes any keyword)"
                                           if d["open_ended"] else ""))
        return "\n".join(lines)
    rows = [("parameter", "type", "default", "unit", "allowed")]
    for p in params:
        default = "(required)" if p["required"] else json.dumps(p["default"])
        if len(default) > DEFAULT_WIDTH:  # long tables and polygons: --json has them whole
            default = default[:DEFAULT_WIDTH - 3] + "..."
        rows.append((p["name"], p["type"], default, p["unit"] or "-",
                     "; ".join(p["allowed"]) or "-"))
    widths = [max(len(r[i]) for r in rows) for i in range(4)]
    lines.append("parameters:")
    for row in rows:
        lines.append("  " + "  ".join(c.ljust(w) for c, w in zip(row[:4], widths))
                     + "  " + row[4])
    if d["open_ended"]:
        lines.append("  (and any other keyword)")
    return "\n".join(lines)


# --- the command ------------------------------------------------------------------------------


def _describe_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("name", metavar="NAME", help="an installed component's name (see "
                                                "'ethogram plugins')")
    p.add_argument("--kind", metavar="KIND",
                   help=f"only this kind of component: {', '.join(KINDS)}")
    p.add_argument("--json", action="store_true", help="print plain data (a list, one object "
                                                       "per kind the name is registered as)")


@command("describe", "show a component: plugin, docstring, parameters with units, spec text",
         _describe_args)
def _describe(args: argparse.Namespace) -> int:
    from ethogram.plugins import get_plugin_manager

    found = describe(get_plugin_manager(), args.name, args.kind)
    if args.json:
        print(json.dumps(found, indent=2))
    else:
        print("\n\n".join(format_description(d) for d in found))
    return 0
