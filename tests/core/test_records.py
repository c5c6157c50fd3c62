"""core._records.frozen_dataclass behaves as dataclass(frozen=True) for the classes that use it."""

import dataclasses
import inspect

import pytest

from core._records import frozen_dataclass
from core.body.inertia import PrincipalInertia
from core.gyrostat.model import DampedMode
from core.linear.rigid_body import Mode
from core.orbit import Orbit
from core.stability.classification import Condition, StabilityResult

USERS = (Mode, DampedMode, Condition, StabilityResult, Orbit, PrincipalInertia)


def _plain_twin(cls):
    """The same class body under dataclass(frozen=True)."""
    ns = {"__annotations__": dict(cls.__annotations__), "__module__": cls.__module__}
    for f in dataclasses.fields(cls):
        if f.default is not dataclasses.MISSING:
            ns[f.name] = f.default
    return dataclasses.dataclass(frozen=True)(type(cls.__name__, (), ns))


@pytest.mark.parametrize("cls", USERS, ids=lambda c: c.__name__)
def test_each_user_is_a_frozen_dataclass_with_the_same_signature(cls):
    twin = _plain_twin(cls)
    assert dataclasses.is_dataclass(cls) and cls.__dataclass_params__.frozen
    assert [f.name for f in dataclasses.fields(cls)] == [f.name for f in dataclasses.fields(twin)]
    ours, theirs = inspect.signature(cls).parameters, inspect.signature(twin).parameters
    assert [(p.name, p.kind, p.default) for p in ours.values()] == [(p.name, p.kind, p.default)
                                                                     for p in theirs.values()]


@pytest.mark.parametrize("cls", USERS, ids=lambda c: c.__name__)
def test_instances_compare_print_hash_and_refuse_assignment_as_a_frozen_dataclass(cls):
    twin = _plain_twin(cls)
    names = [f.name for f in dataclasses.fields(cls) if f.default is dataclasses.MISSING]
    values = {name: (i, f"v{i}") for i, name in enumerate(names)}  # hashable values
    a, b = cls(**values), cls(*values.values())
    t = twin(**values)
    assert a == b and a != cls(**{**values, names[0]: "other"})
    assert repr(a).split("(", 1)[1] == repr(t).split("(", 1)[1]
    assert hash(a) == hash(b)
    assert [getattr(a, f.name) for f in dataclasses.fields(cls)] == [getattr(t, f.name)
                                                                      for f in dataclasses.fields(twin)]
    with pytest.raises(dataclasses.FrozenInstanceError):
        setattr(a, names[0], 5)
    with pytest.raises(dataclasses.FrozenInstanceError):
        delattr(a, names[0])
    with pytest.raises(TypeError):
        cls(*values.values(), "one too many", "and another", *range(10))


def test_defaults_and_missing_arguments_behave_as_dataclasses():
    assert Orbit(7e6) == Orbit(semi_major_axis_m=7e6, eccentricity=0.0)
    with pytest.raises(TypeError, match="semi_major_axis_m"):
        Orbit()


def test_classes_it_cannot_speed_up_are_refused():
    class WithFactory:
        x: list = dataclasses.field(default_factory=list)

    class WithPostInit:
        x: int

        def __post_init__(self):
            pass

    for cls in (WithFactory, WithPostInit):
        with pytest.raises(TypeError, match="plain fields only"):
            frozen_dataclass(cls)
