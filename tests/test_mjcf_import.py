"""MJCF import (``pardesign.io.from_mjcf``): every shipped mechanism, exported and read
back through Pinocchio's MJCF parser, is the same mechanism (mobility, joint limits,
Jacobians, indices, inverse dynamics to 1e-9); placement parameters give the registered
mechanism's design gradients; the CLI takes FILE.xml; bad files give one clear error."""

from __future__ import annotations

import json

import numpy as np
import pytest

import pardesign
from pardesign import mechanisms
from pardesign.analysis import dynamics, trajectories
from pardesign.analysis.global_indices import GlobalIndex
from pardesign.analysis.indices import index_model
from pardesign.analysis.workspace import box_grid
from pardesign.errors import MechanismFileError
from pardesign.io import PlacementParameter, from_mjcf
from pardesign.io.mjcf import write_mjcf
from pardesign.kinematics import closure, velocity
from pardesign.testing import pose_offset, random_closed, reduced, run_cli, run_main

KINEMATIC = ["inv_kappa", "manipulability"]
FIVEBAR_PARAMETERS = [PlacementParameter("l1", ("C1", "C2"), "length", 0.1, 0.5),
                      PlacementParameter("l2", ("P_anchor1", "P_anchor2", "platform"), "length", 0.1, 0.6)]


def _exported(name: str, directory, design=None):
    mech = pardesign.Mechanism(mechanisms.get(name), design)
    path = write_mjcf(mech, closure.assemble(mech).q, directory / f"{name}.xml")
    return mech, path


def _short_motion(mech) -> trajectories.Trajectory:
    """A smooth motion of 1 s away from home and back (a quarter of ``pose_offset``)."""
    t = np.linspace(0.0, 1.0, 21)
    s = 0.25 * np.sin(np.pi * t) ** 2
    x = mech.home_pose()[None, :] + s[:, None] * pose_offset(mech)[None, :]
    return trajectories.from_samples("short", t, x)


def _close(a: np.ndarray, b: np.ndarray, tol: float = 1e-9) -> bool:
    return bool(np.abs(a - b).max() <= tol * max(1.0, float(np.abs(b).max())))


@pytest.mark.parametrize("name", mechanisms.names())
def test_round_trip_is_the_same_mechanism(name, tmp_path, rng):
    ours, path = _exported(name, tmp_path)
    decl = from_mjcf(path)  # actuated joints, platform and task coordinates from the file's metadata
    theirs = pardesign.Mechanism(decl)
    assert decl.trajectory_owner() == name and decl.expected_mobility == ours.declaration.expected_mobility
    assert [j.name for j in theirs.model.record.joints if j.actuated] == ours.model.actuated_joints
    # joint ranges survive the trip (Pinocchio's parser shifts them by ref; the import adds it back)
    bounds = {j.name: (j.lower, j.upper) for j in ours.model.record.joints if j.kind != "spherical"}
    for j in theirs.model.record.joints:
        if j.kind != "spherical":
            assert np.allclose((j.lower, j.upper), bounds[j.name], atol=1e-12), j.name
    np.testing.assert_allclose(theirs.home_pose(), ours.home_pose(), atol=1e-9)
    for x in [ours.home_pose()] + [random_closed(ours, rng).pose for _ in range(2)]:
        qa, qb = closure.inverse_kinematics(ours, x).q, closure.inverse_kinematics(theirs, x).q
        va, vb = velocity.velocity_analysis(ours, qa), velocity.velocity_analysis(theirs, qb)
        assert (va.mobility, va.redundancy) == (vb.mobility, vb.redundancy)
        assert _close(velocity.task_jacobian(theirs, qb), velocity.task_jacobian(ours, qa))
    grid = box_grid(ours.declaration, counts=2)
    names = KINEMATIC + (["inv_kappa_inertial"] if name in ("ups3s", "ankle_uprs") else [])
    a = GlobalIndex(index_model(ours.declaration, ours.design, path="generic"), grid, names, native=False).evaluate(ours.design)
    b = GlobalIndex(index_model(decl, theirs.design, path="generic"), grid, names, native=False, gradient=False).evaluate(theirs.design)
    assert a.coverage == b.coverage
    np.testing.assert_allclose(b.values, a.values, rtol=1e-9)
    traj = _short_motion(ours)
    ta, tb = dynamics.inverse_dynamics(ours, traj).tau, dynamics.inverse_dynamics(theirs, traj).tau
    assert _close(tb, ta)


def test_round_trip_of_a_built_in_trajectory(tmp_path):
    """The imported 3-UPS/S follows Staicu's motion with the declared mechanism's forces."""
    ours, path = _exported("ups3s", tmp_path)
    theirs = pardesign.Mechanism(from_mjcf(path))
    traj = trajectories.builtin("staicu_general", theirs.declaration.trajectory_owner(), 41)
    assert _close(dynamics.inverse_dynamics(theirs, traj).tau, dynamics.inverse_dynamics(ours, traj).tau)


def test_placement_parameters_give_the_registered_design_gradients(tmp_path, rng):
    """The five-bar's link lengths as placement lengths of the imported file: the
    kinematic indices and their design gradients equal the declaration's (whose home is
    written in closed form; the import continues the file's home to each design)."""
    _, path = _exported("fivebar", tmp_path)
    decl = from_mjcf(path, parameters=FIVEBAR_PARAMETERS)
    registered = mechanisms.get("fivebar")
    for _ in range(1 if reduced() else 3):
        design = {"l1": float(rng.uniform(0.22, 0.3)), "l2": float(rng.uniform(0.27, 0.34))}
        grid = box_grid(registered, counts=3)
        ref = GlobalIndex(index_model(registered, registered.resolve_design(design), path="generic"), grid, KINEMATIC,
                          native=False).evaluate(registered.resolve_design(design))
        got = GlobalIndex(index_model(decl, decl.resolve_design(design), path="generic"), grid, KINEMATIC,
                          native=False).evaluate(decl.resolve_design(design))
        np.testing.assert_allclose(got.values, ref.values, rtol=1e-9)
        columns = [list(registered.resolve_design(design)).index(k) for k in ("l1", "l2")]
        np.testing.assert_allclose(got.gradients, ref.gradients[:, columns], rtol=1e-8, atol=1e-10)


def test_home_continues_to_a_new_design_on_the_files_branch(tmp_path):
    """The home of a moved design closes and is the declared elbows-out assembly."""
    _, path = _exported("fivebar", tmp_path)
    decl = from_mjcf(path, parameters=FIVEBAR_PARAMETERS)
    design = {"l1": 0.45, "l2": 0.55}
    theirs = pardesign.Mechanism(decl, design)
    ours = pardesign.Mechanism(mechanisms.get("fivebar"), design)
    assert np.abs(theirs.model.closure_residual(theirs.model.q_home)).max() < 1e-10
    x = ours.home_pose()
    np.testing.assert_allclose(closure.inverse_kinematics(theirs, x).q, closure.inverse_kinematics(ours, x).q, atol=1e-9)


def test_cli_optimizes_an_imported_file_over_named_placements(tmp_path):
    _, path = _exported("fivebar", tmp_path)
    common = ["--objective", "gci", "--vary", "l1=0.2:0.35", "--vary", "l2=0.25:0.4", "--counts", "6", "--starts", "2"]
    imported = run_main("optimize", str(path), "--length", "l1=C1+C2:0.1:0.5",
                       "--length", "l2=P_anchor1+P_anchor2+platform:0.1:0.6", *common, "--out", str(tmp_path / "a"))
    registered = run_main("optimize", "fivebar", *common, "--out", str(tmp_path / "b"))
    assert imported.returncode == 0 and registered.returncode == 0, imported.stderr + registered.stderr
    a = json.loads((tmp_path / "a" / "optimum.json").read_text())["result"]
    b = json.loads((tmp_path / "b" / "optimum.json").read_text())["result"]
    assert a["status"] == b["status"] == "optimal"
    assert a["objective"] == pytest.approx(b["objective"], rel=1e-6)
    for k in ("l1", "l2"):
        assert a["design"][k] == pytest.approx(b["design"][k], abs=1e-5)


def test_cli_analyzes_a_file_with_its_own_task(tmp_path):
    """A file without metadata: the user names the actuated joints and the task."""
    text = _exported("agile_eye", tmp_path)[1].read_text()
    start, end = text.index("<custom>"), text.index("</custom>") + len("</custom>")
    bare = tmp_path / "bare.xml"
    bare.write_text(text[:start] + text[end:])
    missing = run_main("analyze", str(bare))
    assert missing.returncode == 2 and "name the task" in missing.stderr and "Traceback" not in missing.stderr
    acts = ",".join(pardesign.Mechanism(mechanisms.get("agile_eye")).model.actuated_joints)
    out = run_main("analyze", str(bare), "--task", "orientation", "--actuated", acts, "--pose", "0.1,-0.05,0.2", "--json")
    assert out.returncode == 0, out.stderr
    result = json.loads(out.stdout)
    assert result["mobility"] == 3
    # roll, pitch, yaw from home: the registered Agile Eye's ZYX angles with its home at identity
    ours = pardesign.Mechanism(mechanisms.get("agile_eye"))
    ref = velocity.velocity_analysis(ours, closure.inverse_kinematics(ours, [0.1, -0.05, 0.2]).q)
    assert result["condition_number"] == pytest.approx(
        json.loads(run_main("analyze", "agile_eye", "--pose", "0.1,-0.05,0.2", "--json").stdout)["condition_number"], rel=1e-9)
    assert ref.mobility == 3


@pytest.mark.parametrize("content, message", [
    ("<mujoco><worldbody>", "not well-formed XML"),
    ("<robot name='r'/>", "not an MJCF file"),
    ("<mujoco><worldbody><body name='b'><freejoint name='f'/><inertial pos='0 0 0' mass='1' diaginertia='1 1 1'/>"
     "<site name='platform'/></body></worldbody><actuator><motor joint='f'/></actuator></mujoco>", "floating base"),
    ("<mujoco><worldbody><body name='b'><joint name='h' type='hinge' axis='0 0 1'/><inertial pos='0 0 0' mass='1' "
     "diaginertia='1 1 1'/></body></worldbody><actuator><motor joint='h'/></actuator></mujoco>", "platform site 'platform'"),
    ("<mujoco><worldbody><body name='b'><joint name='h' type='hinge' axis='0 0 1'/><inertial pos='0 0 0' mass='1' "
     "diaginertia='1 1 1'/><site name='platform'/></body></worldbody></mujoco>", "name the actuated joints"),
])
def test_bad_files_are_refused_with_one_clear_error(tmp_path, content, message):
    path = tmp_path / "bad.xml"
    path.write_text(content)
    with pytest.raises(MechanismFileError, match=message):
        from_mjcf(path, task="point")
    out = run_main("analyze", str(path), "--task", "point")
    assert out.returncode == 2 and message.split("'")[0] in out.stderr and "Traceback" not in out.stderr


def test_bad_import_options_are_refused(tmp_path):
    _, path = _exported("fivebar", tmp_path)
    with pytest.raises(MechanismFileError, match="actuated joint 'A9'"):
        from_mjcf(path, actuated=["A9"])
    with pytest.raises(MechanismFileError, match="'C7' is neither a joint nor a site"):
        from_mjcf(path, parameters=[PlacementParameter("l1", ("C7",), "length", 0.1, 0.5)])
    with pytest.raises(MechanismFileError, match="hold the file's value 0.25"):
        from_mjcf(path, parameters=[PlacementParameter("l1", ("C1", "C2"), "length", 0.3, 0.5)])
    with pytest.raises(MechanismFileError, match="different lengths"):
        from_mjcf(path, parameters=[PlacementParameter("l", ("C1", "P_anchor1"), "length", 0.1, 0.5)])
    for args, message in ((["--task", "spin"], "task 'spin' unknown"), (["--length", "l1=C1"], "must be NAME=TARGET")):
        out = run_main("analyze", str(path), *args)
        assert out.returncode == 2 and message in out.stderr and "Traceback" not in out.stderr
    out = run_main("analyze", "fivebar", "--task", "point")
    assert out.returncode == 2 and "apply to a mechanism file (FILE.xml, FILE.urdf)" in out.stderr


def test_a_sweep_runs_on_an_imported_file(tmp_path):
    """A sweep sends the declaration to its workers: an import is pickled as the import to repeat."""
    import pickle

    _, path = _exported("fivebar", tmp_path)
    decl = from_mjcf(path, parameters=FIVEBAR_PARAMETERS)
    again = pickle.loads(pickle.dumps(decl))
    assert again.digest == decl.digest and [p.name for p in again.parameters] == ["l1", "l2"]
    out = run_cli("sweep", str(path), "--length", "l1=C1+C2:0.1:0.5", "--vary", "l1=0.2:0.3:3", "--index", "gci",
                  "--counts", "4", "--out", str(tmp_path / "s.zarr"))
    assert out.returncode == 0, out.stderr
    import xarray as xr

    ds = xr.open_zarr(tmp_path / "s.zarr", consolidated=False)
    assert ds["inv_kappa"].shape == (3,) and bool(np.all(np.isfinite(ds["inv_kappa"].values)))


def test_a_file_exported_from_an_import_reads_back(tmp_path):
    """Its closure anchors come back as sites; the import names its own anchors apart."""
    _, path = _exported("fivebar", tmp_path)
    first = pardesign.Mechanism(from_mjcf(path))
    again_path = write_mjcf(first, closure.assemble(first).q, tmp_path / "again.xml")
    again = pardesign.Mechanism(from_mjcf(again_path))
    assert again.declaration.prescribed_workspace == first.declaration.prescribed_workspace
    x = first.home_pose() + np.array([0.02, 0.01])
    assert _close(velocity.task_jacobian(again, closure.inverse_kinematics(again, x).q),
                  velocity.task_jacobian(first, closure.inverse_kinematics(first, x).q))


def test_a_foreign_point_task_takes_the_mobility_and_a_workspace_box(tmp_path):
    """A five-bar without metadata: --task point gives (x, y) for its 2 DoF; --box sets
    the workspace that optimize needs."""
    text = _exported("fivebar", tmp_path)[1].read_text()
    bare = tmp_path / "bare.xml"
    bare.write_text(text[: text.index("<custom>")] + text[text.index("</custom>") + len("</custom>"):])
    decl = from_mjcf(bare, task="point", actuated=["A1", "A2"], workspace=[(-0.05, 0.05), (0.3, 0.4)])
    assert decl.task.names == ("x", "y") and decl.prescribed_workspace == ((-0.05, 0.05), (0.3, 0.4))
    out = run_main("optimize", str(bare), "--task", "point", "--actuated", "A1,A2", "--box", "x=-0.05:0.05",
                  "--box", "y=0.3:0.4", "--length", "l1=C1+C2:0.1:0.5", "--objective", "gci", "--vary", "l1=0.2:0.3",
                  "--counts", "4", "--starts", "2", "--out", str(tmp_path / "o"))
    assert out.returncode == 0, out.stderr
    out = run_main("analyze", str(bare), "--task", "point", "--actuated", "A1")
    assert out.returncode == 2 and "mobility 2 but 1 actuated joint" in out.stderr
    out = run_main("analyze", str(bare), "--task", "orientation", "--actuated", "A1,A2")
    assert out.returncode == 2 and "task 'orientation' with 3 coordinates" in out.stderr


FIVEBAR_BODY = ("<body name='base'><inertial pos='0 0 0' mass='0' diaginertia='0 0 0'/>"
                "<body name='a' pos='-0.1 0 0'><joint name='A1' type='hinge' axis='0 0 1' range='-3 3'/>"
                "<inertial pos='0 0 0' mass='1' diaginertia='1 1 1'/><site name='platform' pos='0.2 0 0'/></body>"
                "<body name='b' pos='0.1 0 0'><joint name='A2' type='hinge' axis='0 0 1' range='-3 3'/>"
                "<inertial pos='0 0 0' mass='1' diaginertia='1 1 1'/></body></body>")


@pytest.mark.parametrize("content, message", [
    ("<mujoco><worldbody>" + FIVEBAR_BODY + "<body name='c'/></worldbody></mujoco>", "2 body trees"),
    ("<mujoco><include file='other.xml'/><worldbody>" + FIVEBAR_BODY + "</worldbody></mujoco>", "<include> is not supported"),
    ("<mujoco><worldbody>" + FIVEBAR_BODY + "</worldbody><actuator><motor joint='A1'/></actuator></mujoco>",
     "no loop closure"),
    ("<mujoco><worldbody>" + FIVEBAR_BODY.replace("pos='-0.1 0 0'", "pos='nan 0 0'") + "</worldbody></mujoco>", "must be finite numbers"),
])
def test_files_pinocchio_would_misread_are_refused(tmp_path, content, message):
    path = tmp_path / "bad.xml"
    path.write_text(content)
    with pytest.raises(MechanismFileError, match=message):
        from_mjcf(path, task="point", actuated=["A1"])


@pytest.mark.parametrize("kwargs, message", [
    ({"actuated": "A1,A2"}, "must be a list of joint names"),
    ({"actuated": ["A1", "A1"]}, "named twice"),
    ({"parameters": 5}, "must be a list of PlacementParameter"),
    ({"parameters": [PlacementParameter("l", ("C1",), "length", float("nan"), 0.5)]}, "must be a finite number"),
    ({"parameters": [PlacementParameter("l1", ("C1", "C2"), "length", 0.0, 0.5)]}, "must be > 0"),
    ({"parameters": [PlacementParameter("1x", ("C1",), "length", 0.1, 0.5)]}, "must be an identifier"),
    ({"characteristic_length": -1.0}, "positive number"),
    ({"actuator_stiffness": [-1.0]}, "positive numbers"),
    ({"workspace": [(0.1, -0.1), (0.3, 0.4)]}, "low < high"),
])
def test_bad_import_arguments_raise_the_file_error(tmp_path, kwargs, message):
    _, path = _exported("fivebar", tmp_path)
    with pytest.raises(MechanismFileError, match=message):
        from_mjcf(path, **kwargs)
    with pytest.raises(MechanismFileError, match="must be a path"):
        from_mjcf(3)  # type: ignore[arg-type]


@pytest.mark.parametrize("name", mechanisms.names())
def test_plain_mujoco_opens_every_export_with_the_models_masses(name, tmp_path):
    """``mujoco.MjModel.from_xml_path`` (no project settings) compiles every export: the file's
    ``boundmass``/``boundinertia`` lift the massless links to MuJoCo's bounds and leave every
    other body's mass as the model's. Pinocchio's parser lifts them too; the import reads the
    links the file lists as massless without mass again."""
    import mujoco
    import pinocchio as pin

    from pardesign.analysis.mujoco_verdict import BOUND_MASS

    mech = pardesign.Mechanism(mechanisms.get(name))
    path = tmp_path / f"{name}.xml"
    write_mjcf(mech, mech.model.q_home, path)
    model = mujoco.MjModel.from_xml_path(str(path))
    total = sum(float(b.mass) for b in mech.model.record.bodies)
    heavy = model.body_mass[model.body_mass > 2 * BOUND_MASS]
    light = model.body_mass[1:][model.body_mass[1:] <= 2 * BOUND_MASS]
    assert float(heavy.sum()) == pytest.approx(total, rel=1e-12)  # the model's masses, untouched
    assert all(m == BOUND_MASS or m == 0.0 for m in light)  # massless links at the bound (the fixed base at 0)
    lifted = len(light)  # Pinocchio reads the massless links (and the fixed base) at the bound too
    assert sum(float(i.mass) for i in pin.buildModelFromMJCF(str(path)).inertias) == pytest.approx(total + lifted * BOUND_MASS, rel=1e-15)
    imported = pardesign.Mechanism(from_mjcf(path))
    assert sum(float(b.mass) for b in imported.model.record.bodies) == pytest.approx(total, rel=1e-15)
