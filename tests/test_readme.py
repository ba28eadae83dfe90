"""The README's worked declaration example runs and behaves as it says."""

from __future__ import annotations

import re
from pathlib import Path

from pardesign.kinematics import closure
from pardesign.kinematics import velocity as kinematics
from pardesign.model.mechanism import Mechanism


def test_readme_declaration_example_closes_with_mobility_one():
    text = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    code = re.search(r"```python\n(.*?)```", text, re.S).group(1)
    namespace: dict = {}
    exec(compile(code, "README.md", "exec"), namespace)  # our own README, not user input
    mech = Mechanism(namespace["Pendulum2"]())
    res = closure.inverse_kinematics(mech, [0.3])
    va = kinematics.velocity_analysis(mech, res.q)
    assert res.residual < 1e-10 and va.mobility == 1 and va.redundancy == 2
    assert abs(va.J[0, 0] - 1.0) < 1e-12
