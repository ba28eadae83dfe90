"""The kinematics layer: loop closure (numeric ``closure``, symbolic ``symbolic_closure``)
and velocity analysis (``velocity``: mobility, parallel Jacobians, singularity measures).
Imports the model layer only."""
