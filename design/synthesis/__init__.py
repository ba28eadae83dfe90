"""The design layer: gradient-based optimization of design parameters, design sweeps on
Dask, and convex stiffness allocation. Builds on the analysis layer."""
