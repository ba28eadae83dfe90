"""pardesign: optimal design of closed-chain (parallel) mechanisms.

A mechanism is declared once (``pardesign.model.declaration``); from that declaration
come a Pinocchio model with loop-closure constraints and a CasADi twin symbolic in the
configuration and the design parameters. The names below are the Python API::

    import pardesign
    decl = pardesign.load("ankle_uprs")                  # a registered declaration
    mech = pardesign.Mechanism(decl, {"r": 0.05})        # at one design [m, rad]
    closed = pardesign.close(mech, [0.1, -0.2])          # loop closure at a pose
    gci = pardesign.WorkspaceMean(decl, "gci", wrt=["r", "L"])
    value, gradient = gci([0.05, 0.10])                  # exact design gradient

Layers (each imports only those before it): ``model``, ``kinematics``, ``analysis``,
``synthesis``, ``io`` and ``viz``, ``app``; ``mechanisms`` holds the declarations.
"""

from typing import TYPE_CHECKING as _TYPE_CHECKING
from typing import Any as _Any

from pardesign.version import __version__

# The API's names, imported when first used (``pardesign.Mechanism``): ``import pardesign``
# and the command line's ``--help`` and ``list`` do not load Pinocchio, CasADi and plotting.
_LAZY = {
    "GlobalIndex": "pardesign.analysis.global_indices", "WorkspaceMean": "pardesign.analysis.global_indices",
    "LOCAL_INDICES": "pardesign.analysis.indices", "IndexSettings": "pardesign.analysis.indices",
    "index_model": "pardesign.analysis.indices", "box_grid": "pardesign.analysis.workspace",
    "MechanismError": "pardesign.errors", "ClosureResult": "pardesign.kinematics.closure",
    "velocity_analysis": "pardesign.kinematics.velocity", "MechanismDeclaration": "pardesign.model.declaration",
    "Parameter": "pardesign.model.declaration", "TaskSpace": "pardesign.model.declaration",
    "placement": "pardesign.model.declaration", "Mechanism": "pardesign.model.mechanism",
}

if _TYPE_CHECKING:
    from typing import Sequence

    import numpy as np

    from pardesign.analysis.global_indices import GlobalIndex, WorkspaceMean
    from pardesign.analysis.indices import LOCAL_INDICES, IndexSettings, index_model
    from pardesign.analysis.workspace import box_grid
    from pardesign.errors import MechanismError
    from pardesign.kinematics.closure import ClosureResult
    from pardesign.kinematics.velocity import velocity_analysis
    from pardesign.model.declaration import MechanismDeclaration, Parameter, TaskSpace, placement
    from pardesign.model.mechanism import Mechanism


def __getattr__(name: str) -> _Any:
    if name in _LAZY:
        import importlib

        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value  # once
        return value
    raise AttributeError(f"module 'pardesign' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))


__all__ = [
    "__version__",
    "ClosureResult",
    "GlobalIndex",
    "IndexSettings",
    "LOCAL_INDICES",
    "Mechanism",
    "MechanismDeclaration",
    "MechanismError",
    "Parameter",
    "TaskSpace",
    "WorkspaceMean",
    "box_grid",
    "close",
    "index_model",
    "load",
    "mechanism_names",
    "placement",
    "velocity_analysis",
]


def load(name: str) -> "MechanismDeclaration":
    """The registered mechanism declaration ``name`` (``mechanism_names()`` lists them);
    an ``UnknownMechanismError`` names the allowed ones."""
    from pardesign import mechanisms

    return mechanisms.get(name)


def mechanism_names() -> list[str]:
    """The names of the registered mechanisms."""
    from pardesign import mechanisms

    return mechanisms.names()


def close(mech: "Mechanism", pose: "Sequence[float] | np.ndarray") -> "ClosureResult":
    """Close the loops of ``mech`` at task coordinates ``pose`` (continuation from home):
    the configuration ``q``, the residual and the iterations, or a ``ClosureError``."""
    from pardesign.kinematics.closure import inverse_kinematics
    from pardesign.model.mechanism import require_mechanism

    return inverse_kinematics(require_mechanism(mech, "close"), pose)
