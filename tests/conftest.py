"""Shared fixtures: the registered mechanisms, a seeded random generator, and the
compiled-code cache of the test runs (``compiled_cache``)."""

from __future__ import annotations

import os

import numpy as np
import pytest

from pardesign import mechanisms
from pardesign.analysis.indices import available_paths

ALL = mechanisms.names()


@pytest.fixture(scope="session", autouse=True)
def compiled_cache(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory):
    """Compiled CasADi code goes to pytest's cache directory of this checkout
    (``.pytest_cache/d/pardesign-compiled``; subprocesses inherit it through the
    environment): a library is found by the hash of its generated C source, the compiler's
    flags and the processor (``pardesign.codegen``), so a later run reuses only code it
    would generate itself. ``PARDESIGN_TEST_EMPTY_CACHE=1`` (or ``-p no:cacheprovider``)
    gives the session an empty cache of its own; ``tests/test_codegen.py`` compiles into
    empty caches in every run."""
    cache = getattr(request.config, "cache", None)
    if cache is None or os.environ.get("PARDESIGN_TEST_EMPTY_CACHE") == "1":
        directory = tmp_path_factory.mktemp("pardesign-cache")
    else:
        directory = cache.mkdir("pardesign-compiled")
        directory.chmod(0o700)  # the cache is trusted only if no one else can write it
    mp = pytest.MonkeyPatch()
    mp.setenv("PARDESIGN_CACHE", str(directory))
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
