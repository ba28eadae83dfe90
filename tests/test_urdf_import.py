"""URDF + closures import (the Gepetto convention) on two robots of Gepetto's
``example-parallel-robots`` (``tests/data/gepetto``), checked against references that do
not go through the import:

- a **raw Pinocchio model** of the same URDF (``pin.buildModelFromUrdf``) closed as the
  convention's loader does (a 3-D or 6-D constraint between the named frames, nothing
  reduced), evaluated at the import's configurations: its closure residual, its
  effector and its velocity map;
- the **five-bar's closed form** (two circle intersections in its plane), its geometry
  read off the raw model at q = 0: direct kinematics, the Jacobian by central
  differences, the conditioning index over a grid, its design mean over a link length
  and the optimum of that mean.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import yaml

import pardesign
from pardesign.errors import MechanismFileError
from pardesign.io.mjcf_checks import PlacementParameter
from pardesign.io.urdf_import import from_urdf
from pardesign.testing import run_main

DATA = Path(__file__).parent / "data" / "gepetto"
FIVEBAR = DATA / "5bar_linkage" / "robot.urdf"
DELTA = DATA / "robot_delta" / "robot.urdf"
BOX = ("--workspace", "y=-0.15:0.15", "--workspace", "z=-0.8:-0.6")
BOX_LIMITS = ((-0.15, 0.15), (-0.8, -0.6))


# ---- the raw Pinocchio model: the convention's reading, nothing reduced ----------------
class Raw:
    def __init__(self, urdf: Path):
        self.model = pin.buildModelFromUrdf(str(urdf))
        self.data = self.model.createData()
        spec = yaml.safe_load(urdf.with_name("robot.yaml").read_text())
        self.pairs = [(self.model.getFrameId(a), self.model.getFrameId(b), t) for (a, b), t in zip(spec["closed_loop"], spec["type"])]
        self.motors = spec["name_mot"]
        self.effector = self.model.getFrameId("effector")

    def residual(self, q: np.ndarray) -> np.ndarray:
        pin.framesForwardKinematics(self.model, self.data, q)
        out = []
        for a, b, t in self.pairs:
            Ma, Mb = self.data.oMf[a], self.data.oMf[b]
            out.append(Mb.translation - Ma.translation)
            if t == "6d":
                out.append(pin.log3(Ma.rotation.T @ Mb.rotation))
        return np.concatenate(out)

    def constraint_jacobian(self, q: np.ndarray, h: float = 1e-7) -> np.ndarray:
        return np.column_stack([(self.residual(q + h * e) - self.residual(q - h * e)) / (2 * h) for e in np.eye(self.model.nq)])

    def effector_position(self, q: np.ndarray) -> np.ndarray:
        pin.framesForwardKinematics(self.model, self.data, q)
        return np.array(self.data.oMf[self.effector].translation)

    def from_import(self, mech: pardesign.Mechanism, q: np.ndarray) -> np.ndarray:
        """The import's configuration in the raw layout (a joint the import made fixed at 0)."""
        raw = np.zeros(self.model.nq)
        for name, j in mech.model.joints.items():
            raw[self.model.joints[self.model.getJointId(name)].idx_q] = q[j.idx_q]
        return raw

    def velocity_map(self, q: np.ndarray) -> np.ndarray:
        """d(effector y, z)/d(motor angles): the minimum-norm passive rates of the raw
        constraint (its free spins move nothing else)."""
        Jc = self.constraint_jacobian(q)
        motors = [self.model.joints[self.model.getJointId(m)].idx_q for m in self.motors]
        passive = [k for k in range(self.model.nq) if k not in motors]
        h = 1e-7
        Jp = np.column_stack([(self.effector_position(q + h * e) - self.effector_position(q - h * e)) / (2 * h) for e in np.eye(self.model.nq)])
        out = []
        for m in motors:
            dq = np.zeros(self.model.nq)
            dq[m] = 1.0
            dq[passive] = -np.linalg.lstsq(Jc[:, passive], Jc[:, m], rcond=1e-10)[0]
            out.append(Jp @ dq)
        return np.array(out).T[1:3]  # the plane's y, z


def rank(A: np.ndarray) -> int:
    s = np.linalg.svd(A, compute_uv=False)
    return int((s > 1e-7 * s[0]).sum())


# ---- the five-bar's closed form, geometry from the raw model at q = 0 ------------------
def rot2(a: float) -> np.ndarray:
    """A rotation of the (y, z) plane by a about +x (every axis of the five-bar is +x)."""
    return np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])


class FiveBar:
    def __init__(self, raw: Raw, l2: float | None = None):
        m, d = raw.model, raw.data
        pin.framesForwardKinematics(m, d, pin.neutral(m))
        at = {n: np.array(d.oMi[m.getJointId(n)].translation)[1:] for n in ("mot1", "free1", "closedloop1_A", "mot2", "free2", "closedloop1_B")}
        for n in at:  # every axis along the world's x: the mechanism moves in (y, z)
            assert np.allclose(np.array(d.oMi[m.getJointId(n)].rotation)[:, 2], [1, 0, 0], atol=1e-12)
        self.M1, self.M2, self.E1, self.E2 = at["mot1"], at["mot2"], at["free1"], at["free2"]
        self.La, self.Lb = np.linalg.norm(self.E1 - self.M1), np.linalg.norm(self.E2 - self.M2)
        self.Ca = np.linalg.norm(at["closedloop1_A"] - self.E1) if l2 is None else l2
        self.Cb = np.linalg.norm(at["closedloop1_B"] - self.E2)
        self.C0 = at["closedloop1_B"]
        P0 = np.array(d.oMf[raw.effector].translation)[1:]
        # the effector in the distal link's frame (origin free2, first axis towards the closure)
        u = (self.C0 - self.E2) / self.Cb
        self.local = np.array([u @ (P0 - self.E2), u[0] * (P0 - self.E2)[1] - u[1] * (P0 - self.E2)[0]])

    def direct(self, qa: np.ndarray, branch: float) -> np.ndarray | None:
        """The effector (y, z) at motor angles ``qa`` on the assembly branch (+1 or -1: the side of the
        closure point from the line of the two elbows)."""
        E1 = self.M1 + rot2(qa[0]) @ (self.E1 - self.M1)
        E2 = self.M2 + rot2(qa[1]) @ (self.E2 - self.M2)
        dvec = E1 - E2
        dist = np.linalg.norm(dvec)
        a = (self.Cb ** 2 - self.Ca ** 2 + dist ** 2) / (2 * dist)
        h2 = self.Cb ** 2 - a ** 2
        if h2 < 0:
            return None
        e = dvec / dist
        C = E2 + a * e + branch * math.sqrt(h2) * np.array([-e[1], e[0]])
        u = (C - E2) / self.Cb
        return E2 + self.local[0] * u + self.local[1] * np.array([-u[1], u[0]])

    def jacobian(self, qa: np.ndarray, branch: float, h: float = 1e-6) -> np.ndarray:
        cols = []
        for k in range(2):
            e = np.zeros(2)
            e[k] = h
            cols.append((self.direct(qa + e, branch) - self.direct(qa - e, branch)) / (2 * h))
        return np.array(cols).T


def actuated(mech: pardesign.Mechanism, q: np.ndarray) -> np.ndarray:
    return np.array([q[mech.model.joints[n].idx_q] for n in ("mot1", "mot2")])


def branch_of(five: FiveBar, qa: np.ndarray, pose: np.ndarray) -> float:
    """The closed-form branch that gives ``pose`` at ``qa`` (+1 or -1), or nan."""
    for b in (1.0, -1.0):
        P = five.direct(qa, b)
        if P is not None and np.abs(P - pose).max() < 1e-9:
            return b
    return math.nan


def grid(counts: int) -> list[np.ndarray]:
    """The task grid of maps: cell centres of the box (the midpoint rule)."""
    axes = [lo + (np.arange(counts) + 0.5) * (hi - lo) / counts for lo, hi in BOX_LIMITS]
    return [np.array([y, z]) for y in axes[0] for z in axes[1]]


@pytest.fixture(scope="module")
def fivebar():
    return from_urdf(FIVEBAR)


@pytest.fixture(scope="module")
def raw_fivebar():
    return Raw(FIVEBAR)


def test_the_five_bar_reads_as_the_file_means(fivebar, raw_fivebar):
    decl, raw = fivebar, raw_fivebar
    # the file's 6-D closure of two coaxial revolutes leaves a free spin: the raw mobility is 3
    mech = pardesign.Mechanism(decl)
    q_home = mech.model.q_home
    raw_home = raw.from_import(mech, q_home)
    assert np.abs(raw.residual(raw_home)).max() < 1e-9
    assert raw.model.nv - rank(raw.constraint_jacobian(raw_home)) == 3
    assert decl.expected_mobility == 2 and len(decl.joints_) == 5
    assert any("closedloop1_B is made fixed" in n for n in decl.import_notes)
    assert pardesign.velocity_analysis(mech, q_home).mobility == 2
    # the plane is found from the axes (+x): the coordinates are the file's y, z, gravity turned with them
    assert decl.task.names == ("y", "z")
    assert np.allclose(decl.gravity, (0.0, -9.81, 0.0), atol=1e-15)
    five = FiveBar(raw)
    branches = set()
    for pose in grid(4):
        closed = pardesign.close(mech, pose)
        raw_q = raw.from_import(mech, closed.q)
        assert np.abs(raw.residual(raw_q)).max() < 1e-9  # the raw model closes at the import's configuration
        assert np.abs(raw.effector_position(raw_q)[1:] - pose).max() < 1e-9
        qa = actuated(mech, closed.q)
        b = branch_of(five, qa, pose)
        assert b in (1.0, -1.0), f"closed form disagrees at {pose}"
        branches.add(b)
        J = np.array(pardesign.velocity_analysis(mech, closed.q).J)
        assert np.allclose(J, five.jacobian(qa, b), rtol=0, atol=1e-7 * np.abs(J).max())
        assert np.allclose(J, raw.velocity_map(raw_q), rtol=0, atol=1e-6 * np.abs(J).max())
    assert len(branches) == 1  # one assembly mode over the box


def test_workspace_map_agrees_with_the_closed_form(fivebar, raw_fivebar, tmp_path):
    store = tmp_path / "ws.nc"
    done = run_main("map", str(FIVEBAR), "--index", "gci", *BOX, "--counts", "8", "--numeric", "--out", str(store))
    assert done.returncode == 0, done.stderr
    import xarray as xr

    ds = xr.open_dataset(store)
    assert int(ds.attrs["path_disagreements"]) == 0
    five, mech = FiveBar(raw_fivebar), pardesign.Mechanism(fivebar)
    values = ds["inv_kappa"].values
    feasible = 0
    for i, y in enumerate(ds["y"].values):
        for k, z in enumerate(ds["z"].values):
            if int(ds["reason"].values[i, k]) != 0:
                continue
            feasible += 1
            closed = pardesign.close(mech, [y, z])
            qa = actuated(mech, closed.q)
            J = five.jacobian(qa, branch_of(five, qa, np.array([y, z])))
            s = np.linalg.svd(J, compute_uv=False)
            assert values[i, k] == pytest.approx(s[-1] / s[0], rel=1e-6)
    assert feasible == 64  # the box is inside the workspace of the home's mode


def closed_form_gci(raw: Raw, l2: float, counts: int, start_qa: np.ndarray, branch: float) -> float:
    """The closed form's workspace mean of 1/kappa at distal length l2, every pose's motor angles by
    Newton on the closed form from the last (continued from ``start_qa``)."""
    five = FiveBar(raw, l2)
    total = 0.0
    qa = start_qa.copy()
    for pose in grid(counts):
        for _ in range(50):
            r = five.direct(qa, branch) - pose
            if np.abs(r).max() < 1e-13:
                break
            qa = qa - np.linalg.solve(five.jacobian(qa, branch), r)
        s = np.linalg.svd(five.jacobian(qa, branch), compute_uv=False)
        total += s[-1] / s[0]
    return total / counts ** 2


def test_design_map_and_optimum_over_a_link_length_agree_with_the_closed_form(fivebar, raw_fivebar, tmp_path):
    length = ("--length", "l2=closedloop1_A:0.35:0.6")
    store = tmp_path / "dm.nc"
    done = run_main("map", str(FIVEBAR), *length, "--vary", "l2=0.40:0.52:3", "--index", "gci", *BOX, "--counts", "6",
                    "--out", str(store))
    assert done.returncode == 0, done.stderr
    import xarray as xr

    ds = xr.open_dataset(store)
    mech = pardesign.Mechanism(fivebar)
    closed = pardesign.close(mech, grid(6)[0])
    qa0 = actuated(mech, closed.q)
    branch = branch_of(FiveBar(raw_fivebar), qa0, grid(6)[0])
    for l2, value in zip(ds["l2"].values, ds["inv_kappa"].values):
        assert float(ds["coverage"].sel(l2=l2)) == 1.0
        assert value == pytest.approx(closed_form_gci(raw_fivebar, float(l2), 6, qa0, branch), rel=1e-6)
    out = tmp_path / "opt"
    done = run_main("optimize", str(FIVEBAR), *length, "--objective", "gci", "--vary", "l2=0.40:0.52", *BOX, "--counts", "6",
                    "--starts", "2", "--out", str(out))
    assert done.returncode == 0, done.stderr
    optimum = json.loads((out / "optimum.json").read_text())
    best = optimum["result"]["design"]["l2"]
    # the closed form's optimum by golden-section search over the same interval
    lo, hi = 0.40, 0.52
    g = (math.sqrt(5) - 1) / 2
    f = lambda l: -closed_form_gci(raw_fivebar, l, 6, qa0, branch)  # noqa: E731
    a, b = hi - g * (hi - lo), lo + g * (hi - lo)
    fa, fb = f(a), f(b)
    while hi - lo > 1e-6:
        if fa < fb:
            hi, b, fb = b, a, fa
            a = hi - g * (hi - lo)
            fa = f(a)
        else:
            lo, a, fa = a, b, fb
            b = lo + g * (hi - lo)
            fb = f(b)
    assert best == pytest.approx((lo + hi) / 2, abs=1e-4)
    assert optimum["result"]["objective"] == pytest.approx(-f((lo + hi) / 2), rel=1e-7)


def test_home_values_choose_the_assembly_mode(fivebar, raw_fivebar):
    """``home_q`` with the other elbow of leg A (from the closed form) closes the home in the mode of
    that elbow: leg A's working sign flips, the rest stays."""
    five, mech = FiveBar(raw_fivebar), pardesign.Mechanism(fivebar)
    q = mech.model.q_home
    home = mech.home_pose()
    qa = actuated(mech, q)
    b = branch_of(five, qa, home)
    E2 = five.M2 + rot2(qa[1]) @ (five.E2 - five.M2)
    assert abs(five.local[1]) < 1e-9  # the effector lies on the line of the distal link (the file's geometry)
    C = E2 + five.Cb * (home - E2) / np.linalg.norm(home - E2)
    # the two elbows of leg A: circle(M1, La) and circle(C, Ca)
    dvec = C - five.M1
    dist = np.linalg.norm(dvec)
    a = (five.La ** 2 - five.Ca ** 2 + dist ** 2) / (2 * dist)
    e = dvec / dist
    n = np.array([-e[1], e[0]])
    elbows = [five.M1 + a * e + s * math.sqrt(five.La ** 2 - a ** 2) * n for s in (1, -1)]
    E1_now = five.M1 + rot2(qa[0]) @ (five.E1 - five.M1)
    other = max(elbows, key=lambda E: np.linalg.norm(E - E1_now))
    angle = lambda v: math.atan2(v[1], v[0])  # noqa: E731
    mot1 = angle(other - five.M1) - angle(five.E1 - five.M1)
    m, d = raw_fivebar.model, raw_fivebar.data
    pin.framesForwardKinematics(m, d, pin.neutral(m))
    A0 = np.array(d.oMi[m.getJointId("closedloop1_A")].translation)[1:]
    free1 = angle(C - other) - angle(A0 - five.E1) - mot1
    wrap = lambda x: (x + math.pi) % (2 * math.pi) - math.pi  # noqa: E731
    home_q = {"mot1": float(wrap(mot1)), "free1": float(wrap(free1)), "mot2": float(qa[1]),
              "free2": float(q[mech.model.joints["free2"].idx_q]), "closedloop1_A": 0.0}
    # the closing revolute turns the sphere onto the other's: the weld's rotation error at 0, undone
    raw_q = np.zeros(m.nq)
    for name, v in home_q.items():
        raw_q[m.joints[m.getJointId(name)].idx_q] = v
    spin = raw_fivebar.residual(raw_q)[3:6]
    assert np.abs(spin[:2]).max() < 1e-9  # about the closing axis only (the loop is planar)
    for sign in (1.0, -1.0):
        raw_q[m.joints[m.getJointId("closedloop1_A")].idx_q] = sign * spin[2]
        if np.abs(raw_fivebar.residual(raw_q)).max() < 1e-9:
            home_q["closedloop1_A"] = float(wrap(sign * spin[2]))
            break
    assert np.abs(raw_fivebar.residual(raw_q)).max() < 1e-9  # an exactly closed configuration of the other elbow
    flipped = from_urdf(FIVEBAR, home_q=home_q)
    m2 = pardesign.Mechanism(flipped)
    assert np.abs(m2.home_pose() - home).max() < 1e-9  # the same pose, the other elbow
    assert actuated(m2, m2.model.q_home)[0] == pytest.approx(wrap(mot1), abs=1e-9)
    first = run_main("analyze", str(FIVEBAR), "--json")
    assert first.returncode == 0, first.stderr
    second = run_main("analyze", str(FIVEBAR), "--home-q", ",".join(f"{k}={v!r}" for k, v in home_q.items()), "--json")
    assert second.returncode == 0, second.stderr
    s1, s2 = json.loads(first.stdout)["assembly_mode"]["signature"], json.loads(second.stdout)["assembly_mode"]["signature"]
    assert s1[0] != s2[0] and s1[1:] == s2[1:]
    assert b in (1.0, -1.0)


def test_the_three_loop_linkage_reads_as_the_file_means(tmp_path):
    """Gepetto's ``robot_delta``: two motors, three 6-D closures of coaxial revolutes, stored
    unassembled; its home (the least-squares closure of the file's zero configuration) lies at the
    edge of its workspace, so the checks run on a box inside it."""
    decl, raw = from_urdf(DELTA), Raw(DELTA)
    mech = pardesign.Mechanism(decl)
    assert decl.expected_mobility == 2 and decl.task.names == ("y", "z")
    assert sum("is made fixed" in n for n in decl.import_notes) == 3
    assert any("not closed" in n for n in decl.import_notes)
    raw_home = raw.from_import(mech, mech.model.q_home)
    assert np.abs(raw.residual(raw_home)).max() < 1e-9  # every weld aligned, not turned by half a turn
    assert raw.model.nv - rank(raw.constraint_jacobian(raw_home)) == 5  # two motions and three free spins
    store = tmp_path / "ws.nc"
    done = run_main("map", str(DELTA), "--index", "gci", "--workspace", "y=-0.005:0.015", "--workspace", "z=-0.044:-0.036",
                    "--counts", "3", "--numeric", "--out", str(store))
    assert done.returncode == 0, done.stderr
    import xarray as xr

    ds = xr.open_dataset(store)
    assert int(ds.attrs["path_disagreements"]) == 0 and int((ds["reason"].values != 0).sum()) == 0
    for i, y in enumerate(ds["y"].values):
        for k, z in enumerate(ds["z"].values):
            pose = np.array([y, z])
            closed = pardesign.close(mech, pose)
            raw_q = raw.from_import(mech, closed.q)
            assert np.abs(raw.residual(raw_q)).max() < 1e-9
            assert np.abs(raw.effector_position(raw_q)[1:] - pose).max() < 1e-9
            J = np.array(pardesign.velocity_analysis(mech, closed.q).J)
            J_raw = raw.velocity_map(raw_q)
            assert np.allclose(J, J_raw, rtol=0, atol=1e-6 * np.abs(J).max())
            s = np.linalg.svd(J_raw, compute_uv=False)
            assert ds["inv_kappa"].values[i, k] == pytest.approx(s[-1] / s[0], rel=1e-5)
    done = run_main("check", str(DELTA))
    assert done.returncode == 0, done.stdout
    assert "closedloop3_B is made fixed" in done.stdout
    drawn = run_main("show", str(DELTA), "--out", str(tmp_path / "delta.png"))  # its base link is a frame of the base
    assert drawn.returncode == 0, drawn.stderr


# ---- a closed-chain leg with a pose task: Gepetto's digit_like ------------------------
DIGIT = DATA / "digit_like" / "robot.urdf"
TALOS = DATA / "talos_like" / "robot.urdf"
ANGLES = [(-0.1, 0.1)] * 3  # roll, pitch, yaw [rad] about the foot's home rotation
LEG_BOXES = {"digit_like": [(-0.50, -0.46), (0.05, 0.09), (-0.78, -0.74)] + ANGLES,  # around each home [m]
             "talos_like": [(0.06, 0.10), (0.07, 0.11), (-0.85, -0.81)] + ANGLES}


class RawLeg(Raw):
    """The raw model of a leg whose task is the pose of its foot: position [m] and the
    roll-pitch-yaw angles of R R_home^T (the import's convention for a file's pose task),
    computed here from Pinocchio's frame placements alone."""

    def __init__(self, urdf: Path, foot: str):
        super().__init__(urdf)
        self.effector = self.model.getFrameId(foot)
        self.R_home = np.eye(3)

    def from_import(self, mech: pardesign.Mechanism, q: np.ndarray) -> np.ndarray:
        """As ``Raw.from_import``, a joint the import made fixed at the value its note states."""
        import re

        raw = super().from_import(mech, q)
        for note in mech.declaration.import_notes:
            for name, value in re.findall(r"(\S+) is made fixed at (\S+) rad", note):
                raw[self.model.joints[self.model.getJointId(name)].idx_q] = float(value)
        return raw

    def task(self, q: np.ndarray) -> np.ndarray:
        pin.framesForwardKinematics(self.model, self.data, q)
        M = self.data.oMf[self.effector]
        E = np.array(M.rotation) @ self.R_home.T
        angles = [math.atan2(E[2, 1], E[2, 2]), math.asin(-E[2, 0]), math.atan2(E[1, 0], E[0, 0])]
        return np.concatenate([np.array(M.translation), angles])

    def task_velocity_map(self, q: np.ndarray) -> np.ndarray:
        """d(task)/d(motor angles) along the constraint (minimum-norm passive rates), by
        central differences of the raw residual and of ``task``."""
        Jc = self.constraint_jacobian(q)
        motors = [self.model.joints[self.model.getJointId(m)].idx_q for m in self.motors]
        passive = [k for k in range(self.model.nq) if k not in motors]
        h = 1e-7
        out = []
        for m in motors:
            dq = np.zeros(self.model.nq)
            dq[m] = 1.0
            dq[passive] = -np.linalg.lstsq(Jc[:, passive], Jc[:, m], rcond=1e-10)[0]
            out.append((self.task(q + h * dq) - self.task(q - h * dq)) / (2 * h))
        return np.array(out).T


def leg(urdf: Path):
    return from_urdf(urdf, platform="foot", task="pose", characteristic_length=0.5)  # about the leg's size [m]


@pytest.fixture(scope="module")
def digit():
    return leg(DIGIT)


def test_a_leg_stored_unassembled_is_closed_at_the_files_motor_values(digit):
    """The file's zero configuration is 0.49 m or rad from closing; Gauss-Newton stalls there
    (its step turns uphill), so the import's trust-region least squares closes it, with the
    six motors held at the file's values and no weld at its half-turn false root."""
    from pardesign.errors import ClosureError
    from pardesign.kinematics import closure

    mech = pardesign.Mechanism(digit)
    raw = RawLeg(DIGIT, "foot")
    assert any("not closed (residual 0.494" in n for n in digit.import_notes)
    with pytest.raises(ClosureError, match="stalls"):
        closure.solve(mech, np.zeros(mech.model.nq))
    q_home = raw.from_import(mech, mech.model.q_home)
    assert np.abs(raw.residual(q_home)).max() < 1e-9  # log3 of every weld: zero only with its frames aligned
    for m in raw.motors:
        assert q_home[raw.model.joints[raw.model.getJointId(m)].idx_q] == 0.0
    assert digit.expected_mobility == 6 and digit.task.names == ("x", "y", "z", "roll", "pitch", "yaw")


def test_a_rods_idle_spin_between_two_ball_joints_is_made_fixed():
    """talos_like: a rod between two 3-revolute ball joints spins about its own axis
    without moving anything else, so the raw chain has one mobility more than its six
    motors; the import fixes one revolute of that spin and keeps everything else."""
    decl = leg(TALOS)
    raw = RawLeg(TALOS, "foot")
    mech = pardesign.Mechanism(decl)
    q = raw.from_import(mech, mech.model.q_home)
    assert raw.model.nv - rank(raw.constraint_jacobian(q)) == 7 and decl.expected_mobility == 6
    spins = [n for n in decl.import_notes if n.startswith("idle spin")]
    assert len(spins) == 1 and "rod" in spins[0].split(";")[1]  # a revolute of a rod's ball joint
    assert np.abs(raw.residual(q)).max() < 1e-9


@pytest.mark.parametrize("urdf", [DIGIT, TALOS], ids=["digit_like", "talos_like"])
def test_the_legs_foot_pose_and_jacobian_are_the_raw_models(urdf):
    from pardesign.analysis.maps import workspace_map
    from pardesign.model.kernel import Reason

    digit = leg(urdf)
    box = LEG_BOXES[urdf.parent.name]
    mech = pardesign.Mechanism(digit)
    raw = RawLeg(urdf, "foot")
    pin.framesForwardKinematics(raw.model, raw.data, raw.from_import(mech, mech.model.q_home))
    raw.R_home = np.array(raw.data.oMf[raw.effector].rotation)
    assert np.abs(raw.task(raw.from_import(mech, mech.model.q_home)) - mech.home_pose()).max() < 1e-9
    ds = workspace_map(digit, ["inv_kappa"], None, box, 2, numeric=True)
    generic = ds["reason"].values.ravel() == Reason.FEASIBLE
    assert generic.sum() >= 20 and (generic == (ds["reason_numeric"].values.ravel() == Reason.FEASIBLE)).all()
    # the configurations the grid closure found (many poses are reached only around the
    # near-singular home, not along a straight path from it)
    from pardesign.kinematics.grid_closure import GridClosure
    from pardesign.model.casadi_twin import twin_of

    grid = pardesign.box_grid(digit, box, 2)
    closure = GridClosure(twin_of(digit, {}), grid.size)
    q, reason = closure.solve_design(grid.points, grid.shape, digit, digit.resolve_design())
    assert (reason[generic] == Reason.FEASIBLE).all()  # (the map's feasible poses are also not singular)
    picked = np.flatnonzero(generic)
    for k in picked[:: max(1, len(picked) // 6)]:
        raw_q = raw.from_import(mech, q[:, k])
        assert np.abs(raw.residual(raw_q)).max() < 1e-9
        assert np.abs(raw.task(raw_q) - grid.points[:, k]).max() < 1e-9
        J = np.array(pardesign.velocity_analysis(mech, q[:, k]).J)
        assert np.allclose(J, raw.task_velocity_map(raw_q), rtol=0, atol=1e-6 * np.abs(J).max())


# ---- bad input: one line naming the element ---------------------------------------------
def _copy(tmp_path: Path, urdf_text: str | None = None, yaml_text: str | None = None) -> Path:
    urdf = tmp_path / "robot.urdf"
    urdf.write_text(urdf_text if urdf_text is not None else FIVEBAR.read_text())
    (tmp_path / "robot.yaml").write_text(yaml_text if yaml_text is not None else FIVEBAR.with_name("robot.yaml").read_text())
    return urdf


@pytest.mark.parametrize("yaml_text, message", [
    ("closed_loop: [['closedloop1_A', 'nowhere']]\ntype: ['6d']\nname_mot: ['mot1', 'mot2']\n", "frame 'nowhere' is not a link"),
    ("closed_loop: [['closedloop1_A', 'closedloop1_B']]\ntype: ['7d']\nname_mot: ['mot1', 'mot2']\n", "type must give one of 3d, 6d"),
    ("closed_loop: []\nname_mot: ['mot1']\n", "closed_loop must be a non-empty list"),
    ("closed_loop: [['closedloop1_A', 'closedloop1_B']]\nname_mot: ['mot1', 'mot9']\n", "actuated joint 'mot9'"),
    ("closed_loop: [['closedloop1_A', 'closedloop1_B']]\nname_mot: ['mot1', 'mot2']\nloops: 1\n", "unknown key"),
    ("closed_loop: [['closedloop1_A', 'closedloop1_B']]\nname_mot: ['mot1', 'mot2']\njoint_name: ['free1']\n"
     "joint_type: ['HELICAL']\n", "joint_type 'HELICAL'"),
    ("closed_loop: [[", "not a YAML closures file"),
    ("!!python/object/apply:os.system ['true']\n", "not a YAML closures file"),
    ("closed_loop: [['closedloop1_A', 'closedloop1_A']]\nname_mot: ['mot1', 'mot2']\n", "names one frame twice"),
    ("closed_loop: [['rod_2', 'closedloop1_A']]\ntype: ['3d']\nname_mot: ['mot1', 'mot2']\n".replace("closedloop1_A']]", "free1']]"),
     "are on one body"),
    ("closed_loop: [['closedloop1_A', 'closedloop1_B']]\nname_mot: ['mot1', 'mot2']\nname_mot: ['free1', 'free2']\n",
     "key 'name_mot' is given twice"),
    # an alias bomb: nine names standing for 9^9 (refused at once, not expanded)
    ("closed_loop: [&a0 [a, a, a, a, a, a, a, a, a], &a1 [*a0, *a0, *a0, *a0, *a0, *a0, *a0, *a0, *a0]]\n"
     "name_mot: [mot1, mot2]\n", r"aliases \(\*name\) are not read"),
    ("closed_loop: " + "[" * 800 + "]" * 800 + "\nname_mot: [mot1, mot2]\n", "not a YAML closures file"),
])
def test_bad_closures_files_are_refused_by_name(tmp_path, yaml_text, message):
    urdf = _copy(tmp_path, yaml_text=yaml_text)
    with pytest.raises(MechanismFileError, match=message):
        from_urdf(urdf)


@pytest.mark.parametrize("edit, message", [
    (lambda t: t.replace('<mass value="24.820995827500130559" />', '<mass value="-1" />', 1), "a mass is not negative"),
    (lambda t: t.replace('<axis xyz="0 0 1" />', '<axis xyz="0 0 0" />', 1), "zero length"),
    (lambda t: t.replace('<origin xyz="0.10000000000000000555', '<origin xyz="nan', 1), "finite number"),
    (lambda t: t.replace('<axis xyz="0 0 1" />', '<axis xyz="0 1" />', 1), "must be 3 finite number"),
    (lambda t: '<!DOCTYPE robot [<!ENTITY l "0.46">]>' + t, "DOCTYPE declaration"),
    (lambda t: t.replace("<robot", "<rob", 1).replace("</robot>", "</rob>"), "not a URDF file"),
    (lambda t: t[: len(t) // 2], "not well-formed XML"),
    (lambda t: t.replace('ixx="0.68085505004432478326"', 'ixx="-5"', 1), "is not an inertia"),
    (lambda t: t.replace('<joint name="free2" type="revolute">', '<joint name="free2" type="revolute"><mimic joint="free1"/>'),
     "mimic joint='free1'"),
    (lambda t: t.replace('<link name="rod_3">', '<link name="built">'), "link 'built' is not unique"),
])
def test_bad_urdf_files_are_refused_by_name(tmp_path, edit, message):
    urdf = _copy(tmp_path, urdf_text=edit(FIVEBAR.read_text()))
    with pytest.raises(MechanismFileError, match=message):
        from_urdf(urdf)


def test_a_name_shared_by_a_link_and_a_joint_is_refused_where_it_is_used(tmp_path):
    text = FIVEBAR.read_text().replace('<joint name="closedloop1_B" type="revolute">', '<joint name="sphere_2" type="revolute">')
    urdf = _copy(tmp_path, urdf_text=text, yaml_text="closed_loop: [['closedloop1_A', 'sphere_2']]\nname_mot: ['mot1', 'mot2']\n")
    with pytest.raises(MechanismFileError, match="'sphere_2' of robot.urdf names several frames .*rename one"):
        from_urdf(urdf)


def test_platforms_and_lengths_on_fixed_frames(tmp_path):
    """A platform fixed to the base is refused; a length on a fixed joint moves its child link (the
    platform ``effector`` hangs from the fixed joint ``effector_frame``)."""
    with pytest.raises(MechanismFileError, match="platform frame 'built' is fixed to the base"):
        from_urdf(FIVEBAR, platform="built")
    decl = from_urdf(FIVEBAR, parameters=[PlacementParameter("E", ("effector_frame",), "length", 0.4, 0.7)])
    short, long = (pardesign.Mechanism(decl, {"E": v}).home_pose() for v in (0.45, 0.6))
    assert np.linalg.norm(long - short) > 0.1  # the effector moved with its joint


def test_continuous_joints_turn_fully(tmp_path):
    urdf = _copy(tmp_path, urdf_text=FIVEBAR.read_text().replace('<joint name="free1" type="revolute">',
                                                                '<joint name="free1" type="continuous">'))
    decl = from_urdf(urdf)
    free1 = next(j for j in decl.joints_ if j.name == "free1")
    assert (free1.lower, free1.upper) == (-math.pi, math.pi)
    assert np.allclose(pardesign.Mechanism(decl).home_pose(), pardesign.Mechanism(from_urdf(FIVEBAR)).home_pose(), atol=1e-12)


def test_command_line_names_the_bad_file_without_a_traceback(tmp_path):
    urdf = _copy(tmp_path, yaml_text="closed_loop: [['closedloop1_A', 'nowhere']]\nname_mot: ['mot1', 'mot2']\n")
    done = run_main("analyze", str(urdf))
    assert done.returncode == 2 and "Traceback" not in done.stderr and "'nowhere'" in done.stderr
    done = run_main("analyze", str(FIVEBAR), "--closures", str(tmp_path / "missing.yaml"))
    assert done.returncode == 2 and "missing.yaml" in done.stderr
    done = run_main("analyze", str(FIVEBAR), "--home-q", "free9=0.1")
    assert done.returncode == 2 and "'free9'" in done.stderr and "allowed: mot1" in done.stderr


def test_the_three_loop_linkages_design_map_and_optimum_agree_with_the_raw_model(tmp_path):
    """A design map over the length of ``free2_rod1``'s placement (the connecting rod of motor 1):
    each design's mean of 1/kappa over a box equals the raw model's, the raw model being the URDF
    with that length written into it, its velocity map taken at the import's closed configurations."""
    length = ("--length", "rod=free2_rod1:0.055:0.065")
    box = ("--workspace", "y=-0.002:0.012", "--workspace", "z=-0.043:-0.037")
    counts = 3
    store = tmp_path / "dm.nc"
    done = run_main("map", str(DELTA), *length, "--vary", "rod=0.058:0.062:2", "--index", "gci", *box, "--counts", str(counts),
                    "--out", str(store))
    assert done.returncode == 0, done.stderr
    import xarray as xr

    ds = xr.open_dataset(store)
    text = DELTA.read_text()
    original = 'name="free2_rod1" type="revolute">\n    <origin xyz="0 -0.059999999999999983902 0"'
    assert original in text
    base = from_urdf(DELTA, parameters=[PlacementParameter("rod", ("free2_rod1",), "length", 0.055, 0.065)])

    def raw_mean(rod: float) -> float:
        folder = tmp_path / f"rod_{rod:.4f}"
        folder.mkdir(exist_ok=True)
        (folder / "robot.urdf").write_text(text.replace(original, original.replace("-0.059999999999999983902", repr(-rod))))
        (folder / "robot.yaml").write_text(DELTA.with_name("robot.yaml").read_text())
        raw = Raw(folder / "robot.urdf")
        mech = pardesign.Mechanism(base, {"rod": rod})
        lows, highs = np.array([-0.002, -0.043]), np.array([0.012, -0.037])
        values = []
        for i in range(counts):
            for k in range(counts):
                pose = lows + (np.array([i, k]) + 0.5) * (highs - lows) / counts
                raw_q = raw.from_import(mech, pardesign.close(mech, pose).q)
                assert np.abs(raw.residual(raw_q)).max() < 1e-9 and np.abs(raw.effector_position(raw_q)[1:] - pose).max() < 1e-9
                s = np.linalg.svd(raw.velocity_map(raw_q), compute_uv=False)
                values.append(s[-1] / s[0])
        return float(np.mean(values))

    for rod, value in zip(ds["rod"].values, ds["inv_kappa"].values):
        assert float(ds["coverage"].sel(rod=rod)) == 1.0
        assert value == pytest.approx(raw_mean(float(rod)), rel=1e-5)
    out = tmp_path / "opt"
    done = run_main("optimize", str(DELTA), *length, "--objective", "gci", "--vary", "rod=0.058:0.062", *box, "--counts",
                    str(counts), "--starts", "1", "--method", "ipopt", "--out", str(out))
    assert done.returncode == 0, done.stderr
    optimum = json.loads((out / "optimum.json").read_text())
    rod = optimum["result"]["design"]["rod"]
    assert optimum["result"]["objective"] == pytest.approx(raw_mean(rod), rel=1e-5)
    # an interior optimum or a bound: no better design next to it
    for other in (max(0.058, rod - 5e-4), min(0.062, rod + 5e-4)):
        assert raw_mean(other) <= optimum["result"]["objective"] * (1 + 1e-6)


@pytest.mark.parametrize("joint_type", ["UJOINT_XY", "UJOINT_ZX", "SPHERICAL"])
def test_joint_types_mean_what_the_conventions_loader_builds(joint_type, rng):
    """``joint_type`` of the closures file replaces a joint as Gepetto's loader does
    (``loader_tools.completeRobotLoader``: a universal joint is a revolute about the joint frame's
    first axis, then one about the second, at the joint's placement; a spherical joint a ball there).
    The replaced records' kinematics equal a Pinocchio model built that way."""
    from pardesign.io import file_tree
    from pardesign.io.mjcf_mujoco import forward
    from pardesign.io.mjcf_parse import read_tree

    urdf = pin.buildModelFromUrdf(str(FIVEBAR))
    joints, _, _, q0 = read_tree(urdf, ["mot1", "mot2"], unset_range_turns=True)
    values = file_tree.split_configuration(joints, q0)
    joints, values = file_tree.replace_joint(joints, values, "free1", joint_type)
    # the loader's model: the joints of the URDF, free1 replaced
    gepetto = pin.Model()
    kinds = {"X": pin.JointModelRX, "Y": pin.JointModelRY, "Z": pin.JointModelRZ}
    ids = {0: 0}
    for jid in range(1, urdf.njoints):
        parent, place, name = ids[int(urdf.parents[jid])], urdf.jointPlacements[jid], urdf.names[jid]
        if name == "free1" and joint_type.startswith("UJOINT"):
            first = gepetto.addJoint(parent, kinds[joint_type[-2]](), place, name + "_" + joint_type[-2])
            ids[jid] = gepetto.addJoint(first, kinds[joint_type[-1]](), pin.SE3.Identity(), name + "_" + joint_type[-1])
        elif name == "free1":
            ids[jid] = gepetto.addJoint(parent, pin.JointModelSpherical(), place, name)
        else:
            ids[jid] = gepetto.addJoint(parent, urdf.joints[jid], place, name)
    data = gepetto.createData()
    for _ in range(5):
        q_gepetto = rng.uniform(-np.pi, np.pi, gepetto.nq)
        for jm in gepetto.joints[1:]:
            if jm.nq == 4:  # a ball: a random unit quaternion (x, y, z, w)
                quat = rng.normal(size=4)
                q_gepetto[jm.idx_q : jm.idx_q + 4] = quat / np.linalg.norm(quat)
        pin.forwardKinematics(gepetto, data, q_gepetto)
        ours = {}
        for j in joints:  # the records' layout: one value per revolute, two for the universal, a quaternion
            jid = gepetto.getJointId(j.name if j.kind != "universal" else j.name + "_" + joint_type[-2])
            k = gepetto.joints[jid].idx_q
            ours[j.name] = q_gepetto[k : k + (2 if j.kind == "universal" else 4 if j.kind == "spherical" else 1)]
        placements = forward(joints, file_tree.join_configuration(joints, ours))
        for name in ("free1", "closedloop1_A"):
            jid = gepetto.getJointId(name if name != "free1" or joint_type == "SPHERICAL" else name + "_" + joint_type[-1])
            R, t = placements[name]
            assert np.allclose(R, data.oMi[jid].rotation, atol=1e-12) and np.allclose(t, data.oMi[jid].translation, atol=1e-12)


def test_a_fixed_joint_type_is_the_other_half_of_the_coaxial_pair(tmp_path):
    """``joint_type: FIXED`` on the closing revolute that the import would keep (closedloop1_A): the
    weld's spin is then gone before the import looks for it, and the mechanism is the same."""
    spec = yaml.safe_load(FIVEBAR.with_name("robot.yaml").read_text())
    spec["joint_name"], spec["joint_type"] = ["closedloop1_A"], ["FIXED"]
    closures = tmp_path / "fixed.yaml"
    closures.write_text(yaml.safe_dump(spec))
    fixed, default = from_urdf(FIVEBAR, closures=closures), from_urdf(FIVEBAR)
    assert any("closedloop1_A: made fixed" in n for n in fixed.import_notes)
    assert not any("free spin" in n for n in fixed.import_notes)
    m1, m2 = pardesign.Mechanism(fixed), pardesign.Mechanism(default)
    for pose in grid(3):
        J1 = np.array(pardesign.velocity_analysis(m1, pardesign.close(m1, pose).q).J)
        J2 = np.array(pardesign.velocity_analysis(m2, pardesign.close(m2, pose).q).J)
        assert np.allclose(J1, J2, atol=1e-10)
    done = run_main("check", str(FIVEBAR))
    assert done.returncode == 0, done.stdout
