"""The application: the command line (a dispatch table, one module per command in
``commands``), ``reproduce`` and ``bench``. The only layer that imports the mechanism
registry by name."""
