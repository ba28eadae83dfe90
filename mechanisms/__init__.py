"""The registry of declared mechanisms: one module per mechanism, one entry per name."""

from __future__ import annotations

from typing import Callable

from design.declaration import MechanismDeclaration
from design.errors import UnknownMechanismError


def _factories() -> dict[str, Callable[[], MechanismDeclaration]]:
    from mechanisms.ankle_uprs import AnkleUpr, AnkleUprs
    from mechanisms.puu3 import Puu3
    from mechanisms.spm import AgileEye, SpmCoaxial
    from mechanisms.ups3s import Ups3s

    return {cls.name: cls for cls in (AnkleUprs, Puu3, Ups3s, SpmCoaxial, AgileEye, AnkleUpr)}


DEFAULT_MECHANISM = "ankle_uprs"


def names() -> list[str]:
    """Registered mechanism names, in registry order."""
    return list(_factories())


def get(name: str) -> MechanismDeclaration:
    """A fresh declaration of the named mechanism."""
    factories = _factories()
    if name not in factories:
        raise UnknownMechanismError(f"unknown mechanism {name!r}; allowed: {', '.join(factories)}")
    return factories[name]()
