"""frozen_dataclass: ``@dataclass(frozen=True)`` for the small result objects built on every request.

A frozen dataclass's generated ``__init__`` stores each field with ``object.__setattr__``, about 0.1 us a
field; a /v1/stability answer builds about a dozen such objects (orbit, inertia, verdicts, conditions,
modes), 70 fields. This decorator keeps everything ``dataclass(frozen=True)`` gives (fields, repr, eq,
hash, the same ``__init__`` signature; assignment raises ``FrozenInstanceError``) and stores the fields
with one update of the instance's ``__dict__`` instead (tests/core/test_records.py).
"""

import dataclasses
from typing import Any, TypeVar, dataclass_transform

T = TypeVar("T")


@dataclass_transform(frozen_default=True)
def frozen_dataclass(cls: type[T]) -> type[T]:
    """dataclass(frozen=True) of cls, with an __init__ that stores all fields in one __dict__ update.

    For plain field lists: positional-or-keyword fields, optional plain defaults; no default_factory,
    no init=False fields, no __post_init__ and no __slots__ (TypeError otherwise).
    """
    cls = dataclasses.dataclass(frozen=True)(cls)
    fields = dataclasses.fields(cls)  # type: ignore[arg-type]
    if (hasattr(cls, "__post_init__") or "__slots__" in cls.__dict__
            or any(not f.init or f.default_factory is not dataclasses.MISSING for f in fields)):
        raise TypeError(f"frozen_dataclass takes plain fields only; {cls.__name__} has more")
    defaults: dict[str, Any] = {}
    params = []
    for f in fields:
        if f.default is dataclasses.MISSING:
            params.append(f.name)
        else:
            defaults[f"_default_{f.name}"] = f.default
            params.append(f"{f.name}=_default_{f.name}")
    stored = ", ".join(f"{f.name!r}: {f.name}" for f in fields)
    source = f"def __init__(self, {', '.join(params)}):\n    self.__dict__.update({{{stored}}})\n"
    namespace: dict[str, Any] = {}
    exec(source, defaults, namespace)  # as dataclasses builds its own __init__
    init = namespace["__init__"]
    init.__qualname__ = f"{cls.__qualname__}.__init__"
    init.__module__ = cls.__module__
    init.__doc__ = f"Store the fields of {cls.__name__} (frozen afterwards)."
    cls.__init__ = init  # type: ignore[method-assign]
    return cls
