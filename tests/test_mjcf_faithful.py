"""MJCF files read as MuJoCo reads them. Each case writes one five-bar twice, in two ways
MuJoCo gives the same meaning: once plainly, once with what Pinocchio 4.1's parser misreads
(a pose on the top-level body, a joint ``pos`` from a ``<default>`` class, a ``connect`` on
a body without a joint). The import must read both as the same mechanism (home pose and
Jacobian), say what it corrected, and MuJoCo's own kinematics of the file (not the import's)
must agree with it. What cannot be corrected is refused by name."""

from __future__ import annotations

import json

import mujoco
import numpy as np
import pytest

import pardesign
from pardesign.errors import MechanismFileError
from pardesign.io.mjcf_import import from_mjcf
from pardesign.testing import run_main


def five_bar(variant: str = "plain", base: str = "", extra_default: str = "", d1_extra: str = "") -> str:
    """A planar five-bar in the x-z plane (hinges about y), closed at the written pose:
    motors at x = -+0.1, proximal links 0.25 up, distal links to P = (0, 0.5)."""
    if variant == "default":  # the elbow's pos from a default class; the body at the proximal link's origin
        d1 = ('<body name="D1" pos="0 0 0"><joint name="B1" type="hinge" class="elbow" axis="0 1 0"/>'
              '<inertial pos="0.05 0 0.375" mass="0.3" diaginertia="1e-3 1e-3 1e-4"/>'
              '<site name="platform" pos="0.1 0 0.5"/>' + d1_extra + '</body>')
        anchor = 'body1="D1" anchor="0.1 0 0.5"'
    elif variant == "jointless":  # the connect on a jointless tip body
        d1 = ('<body name="D1" pos="0 0 0.25"><joint name="B1" type="hinge" axis="0 1 0"/>'
              '<inertial pos="0.05 0 0.125" mass="0.3" diaginertia="1e-3 1e-3 1e-4"/>'
              '<site name="platform" pos="0.1 0 0.25"/>' + d1_extra +
              '<body name="tip" pos="0.1 0 0.25"><inertial pos="0 0 0" mass="0" diaginertia="0 0 0"/></body></body>')
        anchor = 'body1="tip" anchor="0 0 0"'
    else:
        d1 = ('<body name="D1" pos="0 0 0.25"><joint name="B1" type="hinge" axis="0 1 0"/>'
              '<inertial pos="0.05 0 0.125" mass="0.3" diaginertia="1e-3 1e-3 1e-4"/>'
              '<site name="platform" pos="0.1 0 0.25"/>' + d1_extra + '</body>')
        anchor = 'body1="D1" anchor="0.1 0 0.25"'
    return f"""<mujoco model="five">
  <compiler angle="radian"/>
  <default><default class="elbow"><joint pos="0 0 0.25"/></default>{extra_default}</default>
  <worldbody>
    <body name="base" {base}>
      <inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/>
      <body name="L1" pos="-0.1 0 0"><joint name="A1" type="hinge" axis="0 1 0" range="-3 3"/>
        <inertial pos="0 0 0.125" mass="0.5" diaginertia="3e-3 3e-3 1e-4"/>
        {d1}
      </body>
      <body name="L2" pos="0.1 0 0"><joint name="A2" type="hinge" axis="0 1 0" range="-3 3"/>
        <inertial pos="0 0 0.125" mass="0.5" diaginertia="3e-3 3e-3 1e-4"/>
        <body name="D2" pos="0 0 0.25"><joint name="B2" type="hinge" axis="0 1 0"/>
          <inertial pos="-0.05 0 0.125" mass="0.3" diaginertia="1e-3 1e-3 1e-4"/>
        </body>
      </body>
    </body>
  </worldbody>
  <equality><connect name="P" {anchor} body2="D2"/></equality>
  <actuator><motor joint="A1"/><motor joint="A2"/></actuator>
</mujoco>
"""


def read(tmp_path, text: str, name: str):
    path = tmp_path / f"{name}.xml"
    path.write_text(text)
    return path, from_mjcf(path, task="point")


def platform_in_mujoco(path) -> np.ndarray:
    """MuJoCo's world position of the platform site at the file's configuration (qpos0)."""
    model = mujoco.MjModel.from_xml_path(str(path))
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    return np.array(data.site_xpos[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, "platform")])


def jacobian(decl) -> np.ndarray:
    mech = pardesign.Mechanism(decl)
    return np.array(pardesign.velocity_analysis(mech, mech.model.q_home).J)


@pytest.mark.parametrize("variant, note", [("default", "a pos given by a default class"),
                                           ("jointless", "an anchor on a body without a joint of its own")])
def test_what_pinocchio_misreads_is_read_as_mujoco_reads_it(tmp_path, variant, note):
    plain_path, plain = read(tmp_path, five_bar(), "plain")
    path, other = read(tmp_path, five_bar(variant), variant)
    assert not plain.import_notes or all("MuJoCo" not in n for n in plain.import_notes)
    assert any(note in n for n in other.import_notes)
    # the file is closed at its written pose: the home is MuJoCo's platform position, in the plane found
    for p, decl in ((plain_path, plain), (path, other)):
        x, z = platform_in_mujoco(p)[[0, 2]]
        assert decl.task.names == ("z", "x")
        assert pardesign.Mechanism(decl).home_pose() == pytest.approx([z, x], abs=1e-12)
    assert np.allclose(jacobian(other), jacobian(plain), atol=1e-12)


def test_the_top_level_bodys_pose_is_read(tmp_path):
    """A base turned by 90 deg about x and moved: the mechanism now moves in the x-y plane. The
    import finds that plane from MuJoCo's reading and the home is MuJoCo's platform position."""
    base = 'pos="0.3 -0.2 0.1" quat="0.70710678118654757 0.70710678118654757 0 0"'
    path, decl = read(tmp_path, five_bar(base=base), "moved")
    assert any("'base': its pose" in n for n in decl.import_notes)
    x, y, _ = platform_in_mujoco(path)
    assert decl.task.names == ("x", "y")
    assert pardesign.Mechanism(decl).home_pose() == pytest.approx([x, y], abs=1e-12)
    _, plain = read(tmp_path, five_bar(), "plain")
    # the same mechanism, turned: the Jacobian's singular values do not change
    assert np.allclose(np.linalg.svd(jacobian(decl), compute_uv=False), np.linalg.svd(jacobian(plain), compute_uv=False),
                       atol=1e-12)


@pytest.mark.parametrize("edit, message", [
    (lambda t: t.replace("</equality>", '<joint name="couple" joint1="A1" joint2="A2"/></equality>'),
     r"<equality><joint name='couple'> \(a coupling of two joints\) is not supported"),
    (lambda t: t.replace("<actuator>", '<tendon><fixed name="t"><joint joint="A1" coef="1"/></fixed></tendon><actuator>'),
     "<tendon> elements are not supported"),
    # inertia from the geometry for every body: Pinocchio's parser zeroes the bodies without geoms, MuJoCo keeps
    # their <inertial>
    (lambda t: t.replace('<compiler angle="radian"/>', '<compiler angle="radian" inertiafromgeom="true"/>').replace(
        '<inertial pos="-0.05 0 0.125" mass="0.3" diaginertia="1e-3 1e-3 1e-4"/>',
        '<geom type="sphere" size="0.02" pos="0 0 0.1"/>'),
     "weigh .* kg in Pinocchio's reading and .* in MuJoCo's"),
    # eulerseq="XYZ" (intrinsic rotations): Pinocchio's parser composes the three turns otherwise
    (lambda t: t.replace('<body name="D2" pos="0 0 0.25">', '<body name="D2" pos="0 0 0.25" euler="10 25 5">').replace(
        '<compiler angle="radian"/>', '<compiler angle="degree" eulerseq="XYZ"/>').replace('range="-3 3"', 'range="-170 170"'),
     r"joint 'B2': Pinocchio reads its axis as \(.*\), MuJoCo as \(.*\)"),
    (lambda t: t.replace('<inertial pos="-0.05 0 0.125" mass="0.3" diaginertia="1e-3 1e-3 1e-4"/>',
                         '<inertial pos="-0.05 0 0.125" euler="30 20 10" mass="0.3" diaginertia="1e-3 2e-3 3e-3"/>').replace(
        '<compiler angle="radian"/>', '<compiler angle="degree" eulerseq="XYZ"/>').replace('range="-3 3"', 'range="-170 170"'),
     r"the bodies on joint 'B2' have the inertia .* in Pinocchio's reading and .* in MuJoCo's"),
    (lambda t: t.replace('<compiler angle="radian"/>', '<!DOCTYPE mujoco><compiler angle="radian"/>'),
     "DOCTYPE declaration"),
    (lambda t: t.replace('<compiler angle="radian"/>', '<compiler angle="radian"/><option gravity="0 0 nan"/>'),
     r"<option gravity=.0 0 nan.> must be three finite numbers"),
])
def test_what_cannot_be_read_faithfully_is_refused_by_name(tmp_path, edit, message):
    path = tmp_path / "bad.xml"
    path.write_text(edit(five_bar()))
    with pytest.raises(MechanismFileError, match=message):
        from_mjcf(path, task="point")


def test_gravity_is_the_files(tmp_path):
    """``<option gravity>`` (the Moon's, along the file's -z): the import's gravity torques at home
    are the Earth file's scaled by 1.62 / 9.81 (RNEA at rest), and the plane's turn carries it."""
    earth_path, earth = read(tmp_path, five_bar(), "earth")
    moon_text = five_bar().replace('<compiler angle="radian"/>', '<compiler angle="radian"/><option gravity="0 0 -1.62"/>')
    _, moon = read(tmp_path, moon_text, "moon")
    assert np.allclose(moon.gravity, np.array(earth.gravity) * 1.62 / 9.81, atol=1e-15)
    import pinocchio as pin

    torques = []
    for decl in (earth, moon):
        pm = pardesign.Mechanism(decl).model
        torques.append(pin.computeGeneralizedGravity(pm.model, pm.data, pm.q_home).copy())
    assert np.abs(torques[0]).max() > 0.1
    assert np.allclose(torques[1], torques[0] * 1.62 / 9.81, rtol=1e-12, atol=1e-15)
    done = run_main("analyze", str(earth_path), "--task", "point", "--json")
    assert done.returncode == 0 and json.loads(done.stdout)["mobility"] == 2


def test_a_workspace_box_out_of_bounds_is_refused(tmp_path):
    path = tmp_path / "five.xml"
    path.write_text(five_bar())
    with pytest.raises(MechanismFileError, match=r"inside \+-1000"):
        from_mjcf(path, task="point", workspace=[(-1e300, 1e300), (0.0, 1.0)])


def _closed_keyframe(text: str, motors: tuple[float, float]) -> np.ndarray:
    """A closed configuration with the motors at ``motors``, found with MuJoCo's kinematics only:
    Newton on the connect's two anchors over the elbow angles."""
    model = mujoco.MjModel.from_xml_string(text)
    data = mujoco.MjData(model)
    b1, b2 = int(model.eq_obj1id[0]), int(model.eq_obj2id[0])

    def gap(q: np.ndarray) -> np.ndarray:
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        a1 = data.xmat[b1].reshape(3, 3) @ model.eq_data[0][:3] + data.xpos[b1]
        a2 = data.xmat[b2].reshape(3, 3) @ model.eq_data[0][3:6] + data.xpos[b2]
        return (a1 - a2)[[0, 2]]

    q = np.array([motors[0], 0.0, motors[1], 0.0])  # qpos: A1, B1, A2, B2
    for _ in range(30):
        r = gap(q)
        if np.abs(r).max() < 1e-14:
            break
        J = np.column_stack([(gap(q + h) - gap(q - h)) / 2e-7 for h in (np.array([0, 1e-7, 0, 0]), np.array([0, 0, 0, 1e-7]))])
        q[[1, 3]] -= np.linalg.solve(J, r)
    return q


def test_a_keyframe_is_a_home(tmp_path):
    """``home_key``: the file's keyframe is the configuration closed; at a closed keyframe (found
    with MuJoCo alone) the home is MuJoCo's platform position there."""
    q = _closed_keyframe(five_bar(), (0.3, -0.2))
    text = five_bar().replace("</equality>", '</equality><keyframe><key name="bent" qpos="' + " ".join(repr(float(v)) for v in q)
                              + '"/></keyframe>')
    path = tmp_path / "keyed.xml"
    path.write_text(text)
    decl = from_mjcf(path, task="point", home_key="bent")
    model = mujoco.MjModel.from_xml_path(str(path))
    data = mujoco.MjData(model)
    data.qpos[:] = model.key_qpos[0]
    mujoco.mj_kinematics(model, data)
    x, _, z = data.site_xpos[0]
    home = pardesign.Mechanism(decl).home_pose()
    assert home == pytest.approx([z, x], abs=1e-9)
    assert abs(home[1]) > 1e-3  # not the written (symmetric) pose, x = 0
    with pytest.raises(MechanismFileError, match="keyframe 'nowhere' is not in the file; keyframes: bent"):
        from_mjcf(path, task="point", home_key="nowhere")


def test_a_task_frame_expresses_the_task_in_a_base_site(tmp_path):
    """``task_frame``: the coordinates are the platform's in a site of the base (turned 30 deg about
    the hinge axis and moved): MuJoCo's platform and site placements give them."""
    angle = np.radians(30.0)
    quat = f'{float(np.cos(angle / 2))!r} 0 {float(np.sin(angle / 2))!r} 0'
    text = five_bar().replace('<inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/>',
                              f'<inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/><site name="tf" pos="0.05 0 0.02" quat="{quat}"/>')
    path = tmp_path / "framed.xml"
    path.write_text(text)
    decl = from_mjcf(path, task="point", task_frame="tf")
    model = mujoco.MjModel.from_xml_path(str(path))
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    site = lambda n: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, n)  # noqa: E731
    R, o = data.site_xmat[site("tf")].reshape(3, 3), data.site_xpos[site("tf")]
    local = R.T @ (data.site_xpos[site("platform")] - o)
    assert decl.task.names == ("z", "x")  # the hinges are along the frame's y as well
    assert pardesign.Mechanism(decl).home_pose() == pytest.approx([local[2], local[0]], abs=1e-12)
    # gravity in the task frame: the site's axes, then its z, x, y as the task frame's x, y, z
    assert np.allclose(decl.gravity, (R.T @ np.array([0.0, 0.0, -9.81]))[[2, 0, 1]], atol=1e-12)
    with pytest.raises(MechanismFileError, match="not a frame fixed to the base"):
        from_mjcf(path, task="point", task_frame="platform")


def test_a_plane_the_mechanism_does_not_move_in_is_refused(tmp_path):
    path = tmp_path / "five.xml"
    path.write_text(five_bar())
    with pytest.raises(MechanismFileError, match=r"moves in the plane across \(0, 1, 0\).*give --plane zx"):
        from_mjcf(path, task="point", plane="xy")
    assert from_mjcf(path, task="point", plane="zx").task.names == ("z", "x")
