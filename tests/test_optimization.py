"""Design optimization: IPOPT against a fine grid, multistart determinism, infeasibility,
the Pareto front, the optimize command and the benchmark comparison."""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest

from pardesign import mechanisms
from pardesign.app import benchmark
from pardesign.errors import MechanismError
from pardesign.errors import OptimizationError
from pardesign.synthesis.optimization import (
    Constraint,
    Problem,
    pareto_front,
    solve_grid,
    solve,
    solve_ipopt,
    solve_multistart,
)
from pardesign.testing import run_main as run


@pytest.mark.parametrize("name, vary, counts", [
    ("ankle_uprs", [("r", 0.04, 0.08), ("L", 0.08, 0.12)], 12),
    ("puu3", [("R", 0.3, 0.8), ("phi", 0.3, 1.4)], 6),
    ("ups3s", [("l", 0.5, 1.0), ("l1", 0.15, 0.4)], 5),
    ("agile_eye", [("alpha1", 1.2, 1.9), ("alpha2", 1.2, 1.9)], 4),
])
def test_gradient_optimum_beats_the_best_point_of_a_fine_grid_with_fewer_evaluations(name, vary, counts):
    problem = Problem(mechanisms.get(name), "inv_kappa", vary, counts=counts)
    best = solve_ipopt(problem)
    grid = solve_grid(problem, 21)
    assert best.feasible and grid.feasible
    assert best.objective >= grid.objective - 1e-9
    assert best.evaluations < grid.evaluations


def test_multistart_is_deterministic_for_a_seed():
    problem = Problem(mechanisms.get("puu3"), "inv_kappa", [("R", 0.3, 0.8), ("phi", 0.3, 1.4), ("L", 0.6, 1.2)],
                      [Constraint.parse("inv_kappa>=0.1")], counts=5)
    a, b = solve_multistart(problem, 3, seed=7), solve_multistart(problem, 3, seed=7)
    assert a.design == b.design and a.objective == b.objective and a.evaluations == b.evaluations


def test_an_infeasible_problem_is_reported_with_its_violated_constraints():
    problem = Problem(mechanisms.get("puu3"), "inv_kappa", [("R", 0.3, 0.8), ("phi", 0.3, 1.4)],
                      [Constraint.parse("sigma_min>=5")], counts=5)
    for result in (solve_ipopt(problem), solve_grid(problem, 5)):
        assert not result.feasible and result.status == "infeasible"
    assert "sigma_min>=5" in solve_ipopt(problem).violated


@pytest.mark.parametrize("vary, constraints, message", [
    ([("legs", 3, 5)], [], "structural"),
    ([("r", 0.08, 0.04)], [], "upper bound must exceed"),
    ([("r", 0.01, 0.08)], [], "out of bounds"),
    ([], [], "vary at least one"),
])
def test_malformed_problems_are_refused(vary, constraints, message):
    decl = mechanisms.get("spm_coaxial" if vary and vary[0][0] == "legs" else "ankle_uprs")
    with pytest.raises(MechanismError, match=message):
        Problem(decl, "inv_kappa", vary, constraints)
    with pytest.raises(OptimizationError, match="INDEX>=VALUE"):
        Constraint.parse("sigma_min=3")


def test_pareto_front_trades_conditioning_against_the_minimum_force():
    problem = Problem(mechanisms.get("puu3"), "inv_kappa", [("R", 0.3, 0.8), ("phi", 0.3, 1.4)], counts=5)
    first = solve_ipopt(problem).objective
    levels = [0.2, 0.3, 0.4]
    front = pareto_front(problem, "min_force", [lv * 1e3 for lv in levels])
    values = [r.objective for r in front if r.feasible]
    assert len(values) >= 2 and all(v <= first + 1e-9 for v in values)
    assert all(values[i + 1] <= values[i] + 1e-7 for i in range(len(values) - 1))
    # each feasible point holds its level, by a compiled workspace mean built apart from the optimizer's
    import pardesign

    second = pardesign.WorkspaceMean(problem.declaration, "min_force", wrt=["R", "phi"], counts=5)
    objective = pardesign.WorkspaceMean(problem.declaration, "inv_kappa", wrt=["R", "phi"], counts=5)
    for r, level in zip(front, levels):
        if r.feasible:
            z = [r.design["R"], r.design["phi"]]
            assert second(z)[0] >= level * 1e3 * (1 - 1e-7), (level, second(z)[0])
            assert objective(z)[0] == pytest.approx(r.objective, rel=1e-9)


def test_optimize_command_writes_the_optimum_and_flags_infeasibility(tmp_path):
    res = run("optimize", "ankle_uprs", "--objective", "gci", "--vary", "r=0.04:0.08", "--vary", "L=0.08:0.12",
              "--counts", "10", "--out", str(tmp_path))
    assert res.returncode == 0, res.stderr
    doc = json.loads((tmp_path / "optimum.json").read_text())
    assert doc["result"]["feasible"] and doc["result"]["design"]["r"] == pytest.approx(0.04)
    assert (tmp_path / "optimum.png").stat().st_size > 5000
    res = run("optimize", "puu3", "--objective", "gci", "--vary", "R=0.3:0.8", "--constraint", "sigma_min>=5",
              "--counts", "4", "--out", str(tmp_path / "bad"))
    assert res.returncode == 3 and "VIOLATED: sigma_min>=5" in res.stdout
    res = run("optimize", "ankle_uprs", "--objective", "gci", "--vary", "r=0.04", "--out", str(tmp_path))
    assert res.returncode == 2 and "NAME=LO:HI" in res.stderr


def test_benchmark_comparison_flags_value_changes_and_slowdowns():
    old = {"schema": benchmark.SCHEMA, "cases": [{"name": "a", "value": 1.0, "ratio": 100.0}, {"name": "b", "value": 2.0, "ratio": 10.0}]}
    new = copy.deepcopy(old)
    assert benchmark.compare(old, new) == []
    new["cases"][0]["value"] = 1.0 + 1e-3
    new["cases"][1]["ratio"] = 4.0
    problems = benchmark.compare(old, new)
    assert any("a: value" in p for p in problems) and any("b: speed ratio fell" in p for p in problems)
    assert benchmark.compare(old, {"schema": benchmark.SCHEMA, "cases": old["cases"][:1]}) == ["b: missing from the new run"]
    assert benchmark.compare(old, {"schema": benchmark.SCHEMA, "cases": []}) == ["'cases' must be a non-empty list"]
    # the value gate sits at its stated relative tolerance: just inside passes, just outside fails
    for factor, flagged in ((0.5, False), (2.0, True)):
        moved = copy.deepcopy(old)
        moved["cases"][0]["value"] = 1.0 * (1 + factor * benchmark.VALUE_TOLERANCE)
        assert bool(benchmark.compare(old, moved)) is flagged


def test_a_stroke_margin_moves_the_optimum_inside_the_strokes():
    decl = mechanisms.get("puu3")
    vary = [("R", 0.3, 0.8), ("phi", 0.3, 1.4)]
    loose = solve_ipopt(Problem(decl, "inv_kappa", vary, counts=5))
    tight = solve_ipopt(Problem(decl, "inv_kappa", vary, counts=5, stroke_margin=0.05))
    assert loose.feasible and tight.feasible
    assert min(v for k, v in tight.min_margins.items() if k.startswith("stroke")) >= -1e-8
    assert tight.objective <= loose.objective + 1e-9
    with pytest.raises(OptimizationError, match="stroke margin"):
        Problem(decl, "inv_kappa", vary, stroke_margin=-1.0)


def test_the_numeric_check_catches_what_the_fast_path_cannot_see():
    """A passive joint limit is invisible to the closed-form path; the Pinocchio check of
    the final design reports it, and the result is infeasible."""
    from dataclasses import replace

    from pardesign.synthesis.optimization import solve
    from pardesign.mechanisms.ankle_uprs import AnkleUprs

    class TightAnkle(AnkleUprs):
        name = "tight_ankle"

        def build(self, b, p):
            super().build(b, p)
            b.joints[:] = [replace(j, lower=-0.05, upper=0.05) if j.name == "U_bottom" else j for j in b.joints]

    vary = [("r", 0.04, 0.08), ("L", 0.08, 0.12)]
    ok = solve(Problem(AnkleUprs(), "inv_kappa", vary, counts=6))
    assert ok.feasible and ok.numeric_check["reasons"] == {"feasible": 25}
    bad = solve(Problem(TightAnkle(), "inv_kappa", vary, counts=6))
    assert not bad.feasible and any("joint limit" in v for v in bad.violated)


SCREENED = ("ankle_uprs", "stiffness_min", [("r", 0.04, 0.08), ("L", 0.08, 0.12)], "inv_kappa>=0.2")
"""A problem whose per-pose constraint is active at the optimum."""


def test_constraint_screening_meets_every_pose_and_finds_the_optimum_of_all_poses(monkeypatch):
    from pardesign.analysis.indices import index_model
    from pardesign.analysis.workspace import box_grid
    from pardesign.synthesis import optimization as opt
    from pardesign.synthesis import screening

    name, objective, vary, constraint = SCREENED
    decl = mechanisms.get(name)
    problem = Problem(decl, objective, vary, [Constraint.parse(constraint)], counts=8)
    screened = solve_ipopt(problem)
    assert screened.feasible and constraint in screened.active
    monkeypatch.setattr(screening, "SCREEN_MARGIN", np.inf)  # every pose a constraint from the start
    every = solve_ipopt(problem)
    assert every.screening_rounds == 1
    monkeypatch.setattr(screening, "SCREEN_MARGIN", 0.1)
    # a first screen that misses the binding poses: the pose of largest margin only
    real_screen, screens = opt.GridFunctions.screen, []

    def misleading(self, zv):
        screens.append(zv)
        if len(screens) > 1:
            return real_screen(self, zv)
        M = self.evaluate(zv).margins
        selected = np.zeros(M.shape, dtype=bool)
        selected[-1, int(np.argmax(M[-1]))] = True  # the constraint's largest margin only
        return selected

    monkeypatch.setattr(opt.GridFunctions, "screen", misleading)
    sparse = solve_ipopt(problem)
    assert sparse.screening_rounds >= 2  # the grid check found poses it had not seen
    for r in (screened, sparse):
        assert r.objective == pytest.approx(every.objective, rel=1e-6)
        for k, _, _ in vary:
            assert r.design[k] == pytest.approx(every.design[k], rel=1e-5)
        # the constraint at every pose of the grid, evaluated apart from the NLP
        model = index_model(decl, r.design)
        grid = box_grid(decl, counts=8, design=r.design)
        values = np.asarray(model.local_function(["inv_kappa"]).map(grid.size)(grid.points, model.parameter_vector(r.design))[0])
        assert values.min() >= 0.2 - 1e-7


def test_a_failed_start_is_reported_and_never_chosen(monkeypatch):
    """Failures are injected into starts 2 and 3 (deterministically): an IPOPT failure
    with an objective better than any real one, and a success whose margins are NaN."""
    from pardesign.synthesis import optimization as opt
    from pardesign.synthesis import solvers

    problem = Problem(mechanisms.get("ankle_uprs"), "inv_kappa", [("r", 0.04, 0.08), ("L", 0.08, 0.12)], counts=4)
    real, calls = opt.solve_ipopt, []

    def flaky(*args, **kwargs):
        r = real(*args, **kwargs)
        calls.append(r)
        if len(calls) == 2:
            r.status, r.objective = "Invalid_Number_Detected", 10.0
        elif len(calls) == 3:
            r.min_margins = {k: float("nan") for k in r.min_margins}
            r.objective = 20.0
        return r

    monkeypatch.setattr(solvers, "solve_ipopt", flaky)  # the one solve_multistart calls
    best = opt.solve_multistart(problem, starts=4, seed=1)
    reports = best.start_reports
    assert [s["failed"] for s in reports] == [False, True, True, False]
    assert reports[1]["status"] == "Invalid_Number_Detected" and not reports[2]["feasible"]
    assert best.objective == max(reports[i]["objective"] for i in (0, 3)) < 1
    assert best.starts == 4 and best.method == "multistart"


def test_an_active_stroke_ends_inside_its_range_and_passes_the_numeric_check(tmp_path):
    """IPOPT relaxes g >= 0 by 1e-8 by default: the five-bar's optimum then ended with its
    A1 stroke 1e-8 outside the range and the numeric check (exact joint limits) called it
    infeasible. Without the relaxation the active stroke's margin is >= 0. (The declared
    five-bar's A1 turns fully, -pi..pi, which is no limit: the file here gives it a stop at
    3 rad, where the same optimum presses against it.)"""
    import re

    from pardesign.io import PlacementParameter, from_mjcf
    from pardesign.io.mjcf import write_mjcf
    from pardesign.kinematics import closure
    from pardesign.model.mechanism import Mechanism

    mech = Mechanism(mechanisms.get("fivebar"))
    text = write_mjcf(mech, closure.assemble(mech).q, tmp_path / "fivebar.xml").read_text()
    narrow = re.sub(r'(<joint[^>]*name="A1"[^>]*range=")[^"]*(")', r"\g<1>-3.14159265358979 3.0\g<2>", text)
    assert narrow != text
    (tmp_path / "narrow.xml").write_text(narrow)
    decl = from_mjcf(tmp_path / "narrow.xml", parameters=[
        PlacementParameter("l1", ("C1", "C2"), "length", 0.1, 0.5),
        PlacementParameter("l2", ("P_anchor1", "P_anchor2", "platform"), "length", 0.1, 0.6)])
    problem = Problem(decl, "gci", [("l1", 0.2, 0.35), ("l2", 0.25, 0.4)], counts=5)
    result = solve(problem, method="multistart", starts=2)
    assert "stroke A1" in result.active
    assert result.min_margins["stroke A1"] >= 0.0
    assert result.status == "optimal" and result.feasible, result.violated


def test_the_design_box_maps_the_unit_box_onto_the_varied_bounds():
    decl = mechanisms.get("ankle_uprs")
    problem = Problem(decl, "inv_kappa", [("r", 0.04, 0.08), ("L", 0.08, 0.12)], counts=4)
    box, base = problem.box, problem.base_design
    corner = box.design([0.0, 1.0], base)
    assert (corner["r"], corner["L"]) == (0.04, 0.12)
    inside = box.design([0.25, 0.6], base)
    assert inside["r"] == pytest.approx(0.05, abs=1e-15) and inside["L"] == pytest.approx(0.104, abs=1e-15)
    assert {k: v for k, v in inside.items() if k not in ("r", "L")} == {k: v for k, v in base.items() if k not in ("r", "L")}
    assert np.allclose(box.unit({"r": 0.07, "L": 0.09}), [0.75, 0.25], atol=1e-14)
