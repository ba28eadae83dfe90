"""Optimization on the generic closure path: the same optimum as the closed form, any
declaration (the README's Pendulum2, the planar five-bar), and constraints that only the
passive joints can express (passive joint limits, the type-II measure), enforced during
the solve."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from pardesign import mechanisms
from pardesign.analysis.maps import workspace_map
from pardesign.errors import OptimizationError
from pardesign.synthesis import optimization as opt

README = (Path(__file__).resolve().parents[1] / "README.md").read_text()


def test_the_generic_optimum_is_the_closed_forms():
    decl = mechanisms.get("ankle_uprs")
    vary = [("r", 0.04, 0.08), ("L", 0.08, 0.12)]
    closed = opt.solve_ipopt(opt.Problem(decl, "inv_kappa", vary, counts=4, path="closed-form"))
    generic = opt.solve_ipopt(opt.Problem(decl, "inv_kappa", vary, counts=4, path="generic"))
    assert generic.status == closed.status == "optimal"
    assert generic.objective == pytest.approx(closed.objective, rel=1e-9)
    for name, _, _ in vary:
        assert generic.design[name] == pytest.approx(closed.design[name], rel=1e-6, abs=1e-9)


def test_a_declaration_without_a_closed_form_is_optimized():
    """The five-bar: the best base distance for the conditioning over its workspace, at
    least as good as any point of a grid of the same index (independent of the solver)."""
    decl = mechanisms.get("fivebar")
    problem = opt.Problem(decl, "inv_kappa", [("d", 0.05, 0.4)], counts=3)
    assert problem.path == "generic"
    result = opt.solve_ipopt(problem)
    fn = opt.grid_functions(problem)
    grid = [fn.mean(np.array([z])) for z in np.linspace(0, 1, 15)]
    assert result.feasible and result.objective >= max(grid) - 1e-7  # IPOPT stops within 1e-8 of a bound


def test_the_readme_pendulum2_goes_through_optimize():
    namespace: dict = {}
    section = README.split("\n## Declaring a new mechanism\n", 1)[1]
    exec(compile(re.search(r"```python\n(.*?)```", section, re.S).group(1), "README.md", "exec"), namespace)  # our own README
    problem = opt.Problem(namespace["Pendulum2"](), "inv_kappa", [("a", 0.2, 0.6)], counts=3)
    result = opt.solve_ipopt(problem)
    # yaw = R1 for every arm length: J = 1, so the index is 1 at every design
    assert result.feasible and result.objective == pytest.approx(1.0, rel=1e-12)


def test_the_type2_measure_and_passive_limits_are_enforced_during_the_solve():
    """The 3-PUU over its slope and strut length: the unconstrained optimum comes closer to
    the constraint singularity than the threshold allows; with the constraint every pose
    of the grid keeps the measure (recomputed by an independent workspace map), passive
    joints stay in their ranges, and the conditioning pays for it."""
    decl = mechanisms.get("puu3")
    vary = [("phi", 0.8, 1.4), ("L", 0.7, 1.2)]  # L >= 0.7 m: clear of designs whose home cannot be assembled
    base = {"R": 0.8}
    start = np.array([0.75, 0.1])  # phi 1.25 rad, L 0.75 m: every pose closes (the generic path has no smooth reachability)
    free = opt.solve_ipopt(opt.Problem(decl, "inv_kappa", vary, base=base, counts=3, path="generic"), start)
    assert free.feasible, free.violated
    worst_free = np.nanmin(workspace_map(decl, ["type2_measure"], free.design, counts=3, path="generic")["type2_measure"].values)
    threshold = worst_free + 0.01
    constrained = opt.solve_ipopt(opt.Problem(decl, "inv_kappa", vary, [opt.Constraint.parse(f"type2_measure>={threshold}"),
                                                                        opt.Constraint.parse("passive_limits")], base=base, counts=3), start)
    assert constrained.feasible, constrained.violated
    ds = workspace_map(decl, ["type2_measure"], constrained.design, counts=3, path="generic")
    assert np.nanmin(ds["type2_measure"].values) >= threshold - 1e-7 and (ds["reason"].values == 0).all()
    assert constrained.objective < free.objective
    assert constrained.min_margins["type2_measure>=" + f"{threshold:g}"] >= -1e-7


def test_generic_only_constraints_are_refused_on_the_closed_form_path():
    with pytest.raises(OptimizationError, match="need the generic path"):
        opt.Problem(mechanisms.get("puu3"), "inv_kappa", [("phi", 0.8, 1.4)], [opt.Constraint.parse("passive_limits")], path="closed-form")
    with pytest.raises(OptimizationError, match="no closed-form"):
        opt.Problem(mechanisms.get("fivebar"), "inv_kappa", [("d", 0.1, 0.3)], path="closed-form")


def test_the_optimize_command_on_a_mechanism_without_a_closed_form(tmp_path):
    """Exit 0 and a feasible optimum (the numeric check does not look for a closed form
    that is not there)."""
    import json

    from pardesign.testing import run_main

    res = run_main("optimize", "fivebar", "--objective", "gci", "--vary", "d=0.05:0.4", "--counts", "3", "--out", str(tmp_path))
    assert res.returncode == 0, res.stdout + res.stderr
    doc = json.loads((tmp_path / "optimum.json").read_text())
    assert doc["index_path"] == "generic" and doc["result"]["feasible"] and set(doc["result"]["numeric_check"]["reasons"]) == {"feasible"}
