"""The version of pardesign (read by the build, ``--version`` and the provenance records)."""

__version__ = "0.2.0"
