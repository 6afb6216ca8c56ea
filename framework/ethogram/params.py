"""Component parameters: what a component takes, and checking a spec's values against it.

A component's parameters are the ``__init__`` arguments of its class (for attrs classes, the
fields with ``init=True``, by alias), with their annotated types. Specs are checked against
them *before* the component is built, so that a typo or a wrong type is reported at its key
with the fix, not as a ``TypeError`` from deep inside a plugin.
"""

from __future__ import annotations

import inspect
import math
import re
import types
import typing
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import attrs

from ethogram.errors import SpecError, suggest

__all__ = ["ALLOW_NON_FINITE", "TIME_SPANS", "Parameter", "parameters", "check_params",
           "describe_type", "quantity", "UNIT"]

_MISSING = object()

#: attrs field metadata key: ``attrs.field(metadata={ALLOW_NON_FINITE: True})`` lets a float
#: parameter take ``nan`` / ``inf`` / ``-inf``. Without it (or a non-finite default, which says
#: the same) a non-finite number is refused at its key: TOML can write ``nan`` and ``inf``, and
#: they pass a type check but then break arithmetic or the run's JSON metadata.
ALLOW_NON_FINITE = "ethogram.allow_non_finite"


#: parameters with these names (or ending ``_<name>``) are spans of time, in seconds: zero or
#: less is refused at the key (a zero period divided a cycle count by zero deep in a behavior)
TIME_SPANS = ("period", "duration", "interval", "timeout")


def _time_span(name: str) -> bool:
    return any(name == t or name.endswith(f"_{t}") for t in TIME_SPANS)


def _non_finite(value: Any) -> bool:
    if isinstance(value, float):
        return not math.isfinite(value)
    if isinstance(value, list | tuple):
        return any(_non_finite(v) for v in value)
    if isinstance(value, Mapping):
        return any(_non_finite(v) for v in value.values())
    return False


#: the attrs field metadata key that gives a parameter's unit, an SI symbol ("s", "m", "m/s",
#: "rad", "rad/s", "kg"); ``ethogram describe`` prints it. Values are always in SI units.
UNIT = "unit"


def quantity(default: Any, unit: str, **kwargs: Any) -> Any:
    """An attrs field with a default and a unit: ``distance: float = quantity(0.4, "m")``.

    The same as ``attrs.field(default=default, metadata={"unit": unit}, **kwargs)``.
    """
    metadata = {**kwargs.pop("metadata", {}), UNIT: unit}
    return attrs.field(default=default, metadata=metadata, **kwargs)


@attrs.frozen
class Parameter:
    """One parameter of a component."""

    name: str
    annotation: Any = Any
    default: Any = _MISSING
    #: ``nan`` and ``inf`` are values this parameter takes (see :data:`ALLOW_NON_FINITE`)
    non_finite: bool = False

    @property
    def required(self) -> bool:
        return self.default is _MISSING


def _hints(obj: Any) -> dict[str, Any]:
    try:
        return typing.get_type_hints(obj)
    except Exception:  # unresolvable forward references: check nothing rather than fail
        return {}


def parameters(component: Any) -> dict[str, Parameter]:
    """The parameters of a component class or factory function, by name.

    Worked out once per component and remembered: resolving the type hints costs about 5 ms
    a class, which made building 10,000 controllers from one robot spec take minutes.
    """
    try:
        found = _PARAMETERS.get(component)
    except TypeError:  # an unhashable callable: worked out every time
        return _parameters(component)
    if found is None:
        found = _PARAMETERS[component] = _parameters(component)
    return dict(found)


#: :func:`parameters` of the components seen so far (the classes and functions are kept
#: alive, as the registries keep them anyway)
_PARAMETERS: dict[Any, dict[str, Parameter]] = {}


def _parameters(component: Any) -> dict[str, Parameter]:
    if isinstance(component, type) and attrs.has(component):
        hints = _hints(component)
        found = {}
        for field in attrs.fields(component):
            if not field.init:
                continue
            if field.default is attrs.NOTHING:
                default = _MISSING
            elif isinstance(field.default, attrs.Factory):  # type: ignore[arg-type]
                default = None
            else:
                default = field.default
            allow = bool(field.metadata.get(ALLOW_NON_FINITE)) or _non_finite(default)
            found[field.alias] = Parameter(field.alias, hints.get(field.name, Any), default, allow)
        return found
    target = component.__init__ if isinstance(component, type) else component
    try:
        signature = inspect.signature(target)
    except (TypeError, ValueError):
        return {}
    hints = _hints(target)
    found = {}
    for p in signature.parameters.values():
        if p.name == "self" or p.kind in (p.VAR_POSITIONAL,):
            continue
        if p.kind is p.VAR_KEYWORD:
            found["**"] = Parameter("**")
            continue
        default = _MISSING if p.default is inspect.Parameter.empty else p.default
        found[p.name] = Parameter(p.name, hints.get(p.name, Any), default,
                                  default is not _MISSING and _non_finite(default))
    return found


_PLURAL = {"a number": "numbers", "an integer": "integers", "a string": "strings",
           "true or false": "booleans", "a path (string)": "paths"}


def describe_type(annotation: Any) -> str:
    """A short human name for a type annotation (``float``, ``list of str``...)."""
    origin = typing.get_origin(annotation)
    args = typing.get_args(annotation)
    if annotation is Any:
        return "anything"
    if origin in (typing.Union, types.UnionType):
        names = [describe_type(a) for a in args if a is not type(None)]
        text = " or ".join(names)
        return f"{text} (or omit it)" if type(None) in args else text
    if origin is typing.Literal:
        return "one of " + ", ".join(repr(a) for a in args)
    if origin in (list, tuple, typing.Sequence, set, frozenset) or origin is not None and \
            getattr(origin, "__name__", "") in ("Sequence",):
        inner = describe_type(args[0]) if args else "anything"
        return f"a list of {_PLURAL.get(inner, inner)}"
    if origin in (dict, Mapping) or getattr(origin, "__name__", "") == "Mapping":
        inner = describe_type(args[1]) if len(args) == 2 else "anything"
        return f"a table of {_PLURAL.get(inner, inner)}"
    if annotation is float:
        return "a number"
    if annotation is int:
        return "an integer"
    if annotation is bool:
        return "true or false"
    if annotation is str:
        return "a string"
    if annotation is Path:
        return "a path (string)"
    return getattr(annotation, "__name__", str(annotation))


def conforms(value: Any, annotation: Any) -> bool:
    """Whether a TOML value fits ``annotation``; unknown annotations accept anything."""
    if annotation is Any or annotation is object:
        return True
    origin = typing.get_origin(annotation)
    args = typing.get_args(annotation)
    if origin in (typing.Union, types.UnionType):
        return any(conforms(value, a) for a in args)
    if annotation is type(None):
        return value is None
    if origin is typing.Literal:
        return value in args
    if annotation is bool:
        return isinstance(value, bool)
    if annotation is int:
        return isinstance(value, int) and not isinstance(value, bool)
    if annotation is float:
        return isinstance(value, int | float) and not isinstance(value, bool)
    if annotation is str:
        return isinstance(value, str)
    if annotation is Path:
        return isinstance(value, str | Path)
    name = getattr(origin, "__name__", "")
    if origin in (list, tuple, set, frozenset) or name in ("Sequence", "Collection", "Iterable"):
        if not isinstance(value, list | tuple):
            return False
        if origin is tuple and len(args) >= 1 and args[-1] is not Ellipsis:
            return len(value) == len(args) and all(conforms(v, a) for v, a in zip(value, args))
        return not args or all(conforms(v, args[0]) for v in value)
    if origin in (dict,) or name == "Mapping":
        if not isinstance(value, Mapping):
            return False
        return len(args) != 2 or all(conforms(v, args[1]) for v in value.values())
    if isinstance(annotation, type):
        return isinstance(value, annotation) or (annotation is float and isinstance(value, int))
    return True


def check_params(
    kind: str,
    type_name: str,
    component: Any,
    params: Mapping[str, Any],
    *,
    file: object,
    key: str,
) -> None:
    """Raise :class:`SpecError` at the right key if ``params`` do not fit ``component``."""
    declared = parameters(component)
    open_ended = "**" in declared
    for name, value in params.items():
        where = f"{key}.{name}" if key else name
        p = declared.get(name)
        if _non_finite(value) and not (p is not None and p.non_finite):
            raise SpecError(file, where, f"{value!r} is not a finite number",
                            f"give {name} a finite value")
        if p is None:
            if open_ended:
                continue
            known = [n for n in declared if n != "**"]
            close = suggest(name, known)
            fix = f"did you mean {close!r}? " if close else ""
            fix += f"{kind} {type_name!r} takes: {', '.join(known) or 'no parameters'}"
            raise SpecError(file, where, f"unknown parameter of {kind} {type_name!r}", fix)
        if not conforms(value, p.annotation):
            raise SpecError(
                file, where,
                f"expected {describe_type(p.annotation)}, got {type(value).__name__} {value!r}",
                f"write {name} = <{describe_type(p.annotation)}>",
            )
        if (_time_span(name) and isinstance(value, int | float) and not isinstance(value, bool)
                and value <= 0):
            raise SpecError(file, where, f"a span of time must be positive, got {value!r}",
                            f"give {name} in seconds, greater than 0")
    for name, p in declared.items():
        if name != "**" and p.required and name not in params:
            raise SpecError(
                file, f"{key}.{name}" if key else name,
                f"missing required parameter of {kind} {type_name!r}",
                f"add {name} = <{describe_type(p.annotation)}>",
            )


def build(
    kind: str,
    type_name: str,
    component: Callable[..., Any],
    params: Mapping[str, Any],
    *,
    file: object,
    key: str,
    create: Callable[..., Any] | None = None,
) -> Any:
    """Check ``params`` and build the component; construction errors become SpecErrors."""
    from_params = getattr(component, "from_params", None)
    if from_params is None:
        check_params(kind, type_name, component, params, file=file, key=key)
    try:
        if from_params is not None:
            check_params(kind, type_name, component, params, file=file, key=key)
            return from_params(params, create)
        return component(**params)
    except SpecError:
        raise
    except (TypeError, ValueError) as exc:
        rejected = validator_error(exc)
        if rejected is not None and rejected[0] in params:
            name, problem = rejected
            raise SpecError(file, f"{key}.{name}" if key else name, problem,
                            f"write {name} = <{describe_type(declared_type(component, name))}>"
                            if problem.startswith("expected") else "") from None
        text = str(exc) if rejected is None else rejected[1]
        raise SpecError(file, key, f"{kind} {type_name!r} rejected its parameters: {text}",
                        "see the component's documentation for valid values") from None


_NUMBER_CHECK = re.compile(r"^'(\w+)' must be ([<>=!]+ .+): (.*)$", re.S)


def validator_error(exc: BaseException) -> tuple[str, str] | None:
    """``(parameter, clean message)`` for an error raised by an attrs validator, else ``None``.

    attrs' validators pass the field's ``Attribute`` as an argument of the exception (``in_``
    and ``instance_of``), whose ``str()`` would print its whole repr; its number validators
    (``gt``, ``ge``...) name the field only in the text. Either way the spec error belongs at
    the parameter's key, with a message in the words of the spec.
    """
    args = exc.args
    attribute = next((a for a in args[1:] if isinstance(a, attrs.Attribute)), None)
    if attribute is not None:
        name = attribute.alias or attribute.name
        index = args.index(attribute)
        rest = args[index + 1:]
        if isinstance(exc, ValueError) and len(rest) == 2 and "must be in" in str(args[0]):
            options, value = rest
            listing = ", ".join(repr(o) for o in options)
            return name, f"{name} must be one of {listing}, got {value!r}"
        if isinstance(exc, TypeError) and len(rest) == 2 and isinstance(rest[0], type | tuple):
            expected, value = rest
            types = expected if isinstance(expected, tuple) else (expected,)
            wanted = " or ".join(describe_type(t) for t in types)
            return name, f"expected {wanted}, got {type(value).__name__} {value!r}"
        return name, str(args[0]).replace(f"'{name}'", name, 1)
    match = _NUMBER_CHECK.match(str(exc)) if len(args) == 1 else None
    if match:
        name, bound, value = match.groups()
        return name, f"{name} must be {bound}, got {value}"
    return None


def declared_type(component: Any, name: str) -> Any:
    """The annotation of parameter ``name`` of ``component`` (``Any`` if it has none)."""
    p = parameters(component).get(name)
    return Any if p is None else p.annotation
