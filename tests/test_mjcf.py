"""MJCF export: every shipped mechanism exported at home and read back by Pinocchio's own
MJCF parser (an independent reader of the file) has the same joints, closures, frame
placements at other closed configurations and gravity torques as the declaration."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import pardesign
from pardesign import mechanisms
from pardesign.kinematics import closure
from pardesign.testing import random_closed, run_main


def _parsed_configuration(mech, m, q_home: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, list[int]]:
    """The parsed model's configuration for ``q``, and its velocity index of each of our
    velocity coordinates: 1-DoF and universal coordinates are the same numbers (``ref``),
    a ball's quaternion is relative to the exported one."""
    qm = np.array(m.referenceConfigurations["qpos0"])
    v_index = [0] * mech.model.nv
    for j in mech.model.record.joints:
        ji = mech.model.joints[j.name]
        jm = m.joints[m.getJointId(j.name if j.kind != "universal" else f"Composite_{j.name}_1")]
        if j.kind == "spherical":
            home = pin.Quaternion(q_home[ji.idx_q + 3], *q_home[ji.idx_q : ji.idx_q + 3])
            now = pin.Quaternion(q[ji.idx_q + 3], *q[ji.idx_q : ji.idx_q + 3])
            rel = home.inverse() * now
            qm[jm.idx_q : jm.idx_q + 4] = [rel.x, rel.y, rel.z, rel.w]
        else:
            qm[jm.idx_q : jm.idx_q + ji.nq] = q[ji.idx_q : ji.idx_q + ji.nq]
        for k in range(ji.nv):
            v_index[ji.idx_v + k] = jm.idx_v + k
    return qm, v_index


@pytest.mark.parametrize("name", mechanisms.names())
def test_exported_mjcf_reads_back_as_the_same_mechanism(name, tmp_path, rng):
    from pardesign.io.mjcf import write_mjcf

    mech = pardesign.Mechanism(pardesign.load(name))
    q_home = closure.assemble(mech).q
    path = write_mjcf(mech, q_home, tmp_path / f"{name}.xml")
    m, points, frames = pin.buildModelAndConstraintsFromMJCF(str(path))
    pm = mech.model
    assert (m.nq, m.nv) == (pm.nq, pm.nv)
    assert (len(points), len(frames)) == tuple(sum(c.kind == k for c in pm.record.closures) for k in ("point", "weld"))
    d = m.createData()
    for _ in range(3):
        q = random_closed(mech, rng).q
        qm, v_index = _parsed_configuration(mech, m, q_home, q)
        pin.forwardKinematics(m, d, qm)
        pin.updateFramePlacements(m, d)
        pm.update(q, jacobians=False)
        for f in pm.record.frames:
            ours, theirs = pm.data.oMf[pm.frame_ids[f.name]], d.oMf[m.getFrameId(f.name)]
            assert np.abs(theirs.translation - ours.translation).max() < 1e-12, f.name
            assert np.abs(theirs.rotation - ours.rotation).max() < 1e-12, f.name
        zero = np.zeros(pm.nv)
        gravity_ours = pin.rnea(pm.model, pm.data, q, zero, zero)
        gravity_theirs = pin.rnea(m, d, qm, np.zeros(m.nv), np.zeros(m.nv))[v_index]
        assert np.abs(gravity_theirs - gravity_ours).max() <= 1e-9 * max(1.0, np.abs(gravity_ours).max())


def test_export_command_writes_the_file_and_refuses_bad_outputs(tmp_path):
    res = run_main("export", "ups3s", "--pose", "0.1,0,0", "--format", "mjcf", "--out", str(tmp_path / "u.xml"))
    assert res.returncode == 0, res.stderr
    m = pin.buildModelFromMJCF(str(tmp_path / "u.xml"))
    assert m.nq == pardesign.Mechanism(pardesign.load("ups3s")).model.nq
    res = run_main("export", "ups3s", "--format", "mjcf", "--out", str(tmp_path / "u.urdf"))
    assert res.returncode == 2 and "must end in .xml" in res.stderr
    res = run_main("export", "ups3s", "--format", "mjcf", "--out", str(tmp_path / "missing" / "u.xml"))
    assert res.returncode == 2 and "does not exist" in res.stderr
