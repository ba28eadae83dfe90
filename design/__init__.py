"""Closed-chain mechanism analysis and design: declarations, the Pinocchio model and its
CasADi twin, loop closure, Jacobians and singularities."""
