"""The model layer: how a mechanism is declared and the two backends built from it.

Declarations (``declaration``) written with backend-agnostic math (``symbolic``), body
inertias (``inertia``), elastic-link data (``elastic``, ``beams``), the shared kernels of
the numeric and symbolic paths (``kernel``), the Pinocchio model (``pinocchio_model``), the
CasADi twin (``casadi_twin``) and a declaration at one numeric design (``mechanism``).
Nothing here imports a layer above it.
"""
