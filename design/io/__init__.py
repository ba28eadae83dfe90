"""Files in and out: atomic writes, map stores (Zarr, NetCDF), JSON documents, trajectory
CSV files, MJCF export and import (``pardesign.io.from_mjcf``), URDF + closures import
(``pardesign.io.from_urdf``). Parses user files as data (no eval, exec or pickle)."""

from typing import Any


def __getattr__(name: str) -> Any:  # lazy: importing a light io module must not import the MJCF reader
    if name in ("from_mjcf", "PlacementParameter"):
        from pardesign.io import mjcf_import

        return getattr(mjcf_import, name)
    if name == "from_urdf":
        from pardesign.io import urdf_import

        return urdf_import.from_urdf
    raise AttributeError(f"module 'pardesign.io' has no attribute {name!r}")
