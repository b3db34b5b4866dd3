"""Settings as dataclasses: one instance, whether it came from Hydra, a mapping of overrides or nothing."""

from __future__ import annotations

import dataclasses
from typing import Mapping, TypeVar

from lfo.utils.errors import InputError

T = TypeVar("T")


def section(cls: type[T], value: T | Mapping | None, where: str | None = None) -> T:
    """``value`` as a ``cls`` instance: itself, or ``cls`` with a mapping's keys overriding its defaults.

    Raises InputError naming the unknown keys (and the known ones) of a mapping.
    """
    if isinstance(value, cls):
        return value
    if value is None:
        return cls()
    if dataclasses.is_dataclass(value):
        value = dataclasses.asdict(value)
    if not isinstance(value, Mapping):
        raise InputError(f"{where or cls.__name__}: expected a mapping of settings, got {value!r:.60}")
    names = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(value) - names)
    if unknown:
        raise InputError(f"{where or cls.__name__}: unknown settings {unknown}; expected some of {sorted(names)}")
    return cls(**dict(value))
