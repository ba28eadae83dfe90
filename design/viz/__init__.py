"""Figures: maps, dynamics and optimization plots, 3-D drawings of a mechanism. Drawing
only: every number a figure shows is computed by the analysis layer."""
