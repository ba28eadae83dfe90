"""Value-keyed caches and thread safety of model building."""

from __future__ import annotations

import concurrent.futures

import casadi as ca
import numpy as np

from pardesign import mechanisms
from pardesign.analysis import indices
from pardesign.analysis.indices import IndexModel, index_model

FOUR = ("ankle_uprs", "puu3", "ups3s", "spm_coaxial")


def test_two_declaration_objects_of_one_mechanism_share_the_index_model():
    first = index_model(mechanisms.get("puu3"))
    second = index_model(mechanisms.get("puu3"))  # a new declaration object, equal in value
    assert second is first
    assert index_model(mechanisms.get("spm_coaxial"), {"legs": 4}) is not index_model(mechanisms.get("spm_coaxial"), {"legs": 3})


def _signature(model: IndexModel) -> tuple[str, ...]:
    """The reachability conditions of a model, as text (what the mask and the optimizer use)."""
    return tuple(str(r) for r in model.roots) + ("|",) + tuple(str(r) for r in model.design_roots)


def test_index_models_built_in_threads_equal_those_built_alone():
    """Square roots are recorded per context, so models built at the same time in threads
    get each their own reachability conditions (module globals mixed them)."""
    alone = {n: _signature(IndexModel(mechanisms.get(n))) for n in FOUR}
    with concurrent.futures.ThreadPoolExecutor(max_workers=4) as pool:
        for _ in range(3):
            built = dict(zip(FOUR, pool.map(lambda n: _signature(IndexModel(mechanisms.get(n))), FOUR)))
            assert built == alone
    # and the conditions are those of each mechanism: the ankle and the SPM differ
    assert alone["ankle_uprs"] != alone["spm_coaxial"] and len(alone["ankle_uprs"]) > 1


def test_cached_models_in_threads_give_the_serial_values():
    decl = mechanisms.get("ups3s")
    model = index_model(decl)
    f = model.local_function(["inv_kappa"])
    x = decl.home_pose(decl.resolve_design())
    p = model.parameter_vector(decl.resolve_design())
    serial = float(f(x, p)[0])
    with concurrent.futures.ThreadPoolExecutor(max_workers=4) as pool:
        values = list(pool.map(lambda _: float(index_model(mechanisms.get("ups3s")).local_function(["inv_kappa"])(x, p)[0]), range(8)))
    assert np.allclose(values, serial, rtol=0, atol=0) and 0 < serial <= 1
