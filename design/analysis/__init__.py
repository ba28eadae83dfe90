"""The analysis layer: local indices, workspaces, global indices, maps (as in-memory
Datasets), closed-chain dynamics and stiffness. Analyses compute; they neither write
files nor draw (that is ``pardesign.io`` and ``pardesign.viz``)."""
