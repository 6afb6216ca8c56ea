"""Components whose copies keep all their state: pickling beyond an attrs class's fields.

Vector envs (SuperSuit, Gymnasium) and Ray move scenes, and the behaviors, sensors and
learners inside them, between processes by pickling them, and deep-copy them. Components are
usually ``@attrs.define`` classes, which are slotted: attrs gives them a ``__getstate__`` that
returns their declared fields only. Their kernel base classes (:class:`~ethogram.Behavior`,
:class:`~ethogram.Learner`...) are not slotted, so instances also have a ``__dict__``, and
whatever a set-up method or a base class puts there (``Learner.bind``'s ``options``, an
arbiter's bound ``behaviors``, a behavior's commands precomputed in
``__attrs_post_init__``) was silently dropped by a copy, which then crashed or chose
differently.

:class:`KeepsState` fixes it for every subclass, the plugins' and third parties' alike, at the
moment the class is made: when attrs has given a class its fields-only pickling, the class's
``__getstate__`` / ``__setstate__`` are wrapped to carry the instance ``__dict__`` too. Plugins
still declare set-up state as fields where they can (it documents it), and
``ethogram.testing.check_copyable`` checks the round trip for every registered component.

Rejected: declaring the base classes' attributes as fields of every subclass (every learner
would repeat ``options``, ``last_criterion``, ``last_values``), and ``attrs.define(
getstate_setstate=False)`` on each class (every author would have to know).
"""

from __future__ import annotations

from typing import Any

__all__ = ["KeepsState"]

_DICT = "__dict__"


class KeepsState:
    """Mixin of the kernel's component base classes: copies keep fields and ``__dict__``."""

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        own = cls.__dict__
        get, put = own.get("__getstate__"), own.get("__setstate__")
        # only the pickling attrs generates for a slotted class (a class's own methods stay)
        if "__slots__" not in own or "__attrs_attrs__" not in own or get is None or put is None \
                or getattr(get, "__keeps_state__", False) or not cls.__dictoffset__:
            return  # (no __dictoffset__: instances have no __dict__, the fields are all)

        def __getstate__(self: Any) -> dict[str, Any]:
            state = dict(get(self))
            extra = self.__dict__
            if extra:
                state[_DICT] = dict(extra)
            return state

        def __setstate__(self: Any, state: Any) -> None:
            extra = None
            if isinstance(state, dict) and _DICT in state:
                state = dict(state)
                extra = state.pop(_DICT)
            put(self, state)
            if extra:
                self.__dict__.update(extra)

        __getstate__.__keeps_state__ = True  # type: ignore[attr-defined]
        cls.__getstate__ = __getstate__  # type: ignore[method-assign]
        cls.__setstate__ = __setstate__  # type: ignore[attr-defined]

