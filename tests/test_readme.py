"""The README's examples run and do what they say: the declaration example, the Python
API example, and the table of optimized designs against the stored results."""

from __future__ import annotations

import itertools
import json
import re
from pathlib import Path

import numpy as np
import pytest

from pardesign import mechanisms
from pardesign.analysis.global_indices import GlobalIndex
from pardesign.analysis.indices import index_model
from pardesign.analysis.workspace import box_grid
from pardesign.kinematics import closure
from pardesign.kinematics import velocity as kinematics
from pardesign.model.mechanism import Mechanism

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


def _block(heading: str) -> str:
    """The first ```python block of the README section ``heading``."""
    section = README.split(f"\n## {heading}\n", 1)[1].split("\n## ", 1)[0]
    return re.search(r"```python\n(.*?)```", section, re.S).group(1)


def _run(code: str) -> dict:
    namespace: dict = {}
    exec(compile(code, "README.md", "exec"), namespace)  # our own README, not user input
    return namespace


def test_readme_declaration_example_closes_with_mobility_one():
    namespace = _run(_block("Declaring a new mechanism"))
    mech = Mechanism(namespace["Pendulum2"]())
    res = closure.inverse_kinematics(mech, [0.3])
    va = kinematics.velocity_analysis(mech, res.q)
    assert res.residual < 1e-10 and va.mobility == 1 and va.redundancy == 2
    assert abs(va.J[0, 0] - 1.0) < 1e-12
    # the arm lies along x, and so does its rod's axis: the small moment m r^2 / 2 is about x
    about_com = mech.model.model.inertias[mech.model.model.getJointId("R1")].inertia
    np.testing.assert_allclose(np.diag(about_com), [1.0 * 0.01**2 / 2, *(2 * [1.0 * (3 * 0.01**2 + 0.3**2) / 12])], rtol=1e-12)


def test_readme_python_api_example_optimizes_with_exact_gradients(capsys):
    ns = _run(_block("Python API"))
    gci, best = ns["gci"], ns["best"]
    assert ns["closed"].residual < 1e-10
    # the gradient it hands to scipy is the derivative: central differences of the value
    z = np.array([0.05, 0.10])
    _, grad = gci(z)
    for k in range(2):
        h = np.zeros(2)
        h[k] = 1e-6
        fd = (gci(z + h)[0] - gci(z - h)[0]) / 2e-6
        assert grad[k] == pytest.approx(fd, rel=1e-6, abs=1e-9)
    # and the optimum it finds is at least the best point of a grid of the same function
    lo, hi = np.array(gci.bounds).T
    grid = [gci(np.array(c))[0] for c in itertools.product(*[np.linspace(a, b, 9) for a, b in zip(lo, hi)])]
    assert -best.fun >= max(grid) - 1e-9
    assert np.all(best.x >= lo) and np.all(best.x <= hi)


def _readme_optimum_row(name: str) -> str:
    """The "optimum" cell of the README's table of optimized designs."""
    table = README.split("| mechanism | objective (workspace mean) and constraints | paper's design | optimum |", 1)[1].split("\n\n", 1)[0]
    return next(line for line in table.splitlines() if line.startswith(f"| {name} |")).split("|")[4]


@pytest.mark.parametrize("name", ["ankle_uprs", "puu3", "ups3s", "spm_coaxial"])
def test_readme_optimized_designs_are_the_stored_results_and_the_code_reproduces_their_values(name):
    """The README's optimum column states the stored results (results/optimization.json),
    and the compiled index of the code as it is gives the stored objective at the stored
    design (so neither the table nor the store is stale)."""
    from pardesign.app.reproduce import OPTIMIZATIONS

    stored = json.loads((ROOT / "results" / "optimization.json").read_text())[name]["result"]
    row = _readme_optimum_row(name)
    printed = float(re.search(r":\s*(\d+\.\d+)", row).group(1))  # "design: value"
    assert printed == pytest.approx(stored["objective"], abs=5e-4), row
    objective, vary, _, counts = OPTIMIZATIONS[name]
    decl = mechanisms.get(name)
    design = decl.resolve_design(stored["design"])
    value = GlobalIndex(index_model(decl, design), box_grid(decl, counts=counts, design=design), [objective]).evaluate(design)
    assert value.values[0] == pytest.approx(stored["objective"], rel=1e-9)
    assert stored["feasible"] and not stored["violated"]
