"""The registry of declared mechanisms: one module per mechanism, one entry per name."""

from __future__ import annotations

from typing import Callable

from pardesign.model.declaration import MechanismDeclaration
from pardesign.errors import UnknownMechanismError, did_you_mean


def _factories() -> dict[str, Callable[[], MechanismDeclaration]]:
    from pardesign.mechanisms.ankle_uprs import AnkleUpr, AnkleUprs
    from pardesign.mechanisms.puu3 import Puu3
    from pardesign.mechanisms.spm import AgileEye, SpmCoaxial
    from pardesign.mechanisms.delta import Delta
    from pardesign.mechanisms.planar import FiveBar, Rpr3
    from pardesign.mechanisms.ups3s import Ups3s

    return {cls.name: cls for cls in (AnkleUprs, Puu3, Ups3s, SpmCoaxial, AgileEye, AnkleUpr, Rpr3, FiveBar, Delta)}


DEFAULT_MECHANISM = "ankle_uprs"


def names() -> list[str]:
    """Registered mechanism names, in registry order."""
    return list(_factories())


def get(name: str) -> MechanismDeclaration:
    """A fresh declaration of the named mechanism."""
    factories = _factories()
    if not isinstance(name, str):
        raise UnknownMechanismError(f"a mechanism name is a str, not {type(name).__name__} {name!r}; allowed: {', '.join(factories)}")
    if name not in factories and name.lower().endswith(".xml"):
        raise UnknownMechanismError(f"{name!r} is a file name, not a registered mechanism: read an MJCF file with "
                                    f"pardesign.io.from_mjcf({name!r}); registered: {', '.join(factories)}")
    if name not in factories:
        raise UnknownMechanismError(f"unknown mechanism {name!r}{did_you_mean(name, list(factories))}; "
                                    f"allowed: {', '.join(factories)}")
    return factories[name]()
