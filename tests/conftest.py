"""Shared fixtures: the registered mechanisms, a seeded random generator, and a
compiled-code cache private to this test session."""

from __future__ import annotations

import numpy as np
import pytest

from pardesign import mechanisms
from pardesign.analysis.indices import available_paths

ALL = mechanisms.names()


@pytest.fixture(scope="session", autouse=True)
def private_compiled_cache(tmp_path_factory: pytest.TempPathFactory):
    """Compiled CasADi code goes to a directory of this session only (subprocesses inherit
    it through the environment), so no test reads code another run left behind."""
    mp = pytest.MonkeyPatch()
    mp.setenv("PARDESIGN_CACHE", str(tmp_path_factory.mktemp("pardesign-cache")))
    yield
    mp.undo()


@pytest.fixture(params=ALL)
def name(request) -> str:
    return request.param


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20261214)


@pytest.fixture(params=[n for n in ALL if "closed-form" in available_paths(mechanisms.get(n))])
def closed_form_name(request) -> str:
    """A registered mechanism that declares a closed-form inverse kinematics."""
    return request.param
