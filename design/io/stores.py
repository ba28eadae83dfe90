"""Map stores: xarray Datasets in Zarr (a directory) or NetCDF (a file), written atomically."""

from __future__ import annotations

import os
from pathlib import Path

import xarray as xr

from pardesign.errors import StoreError
from pardesign.io.atomic import atomic_output

STORE_SUFFIXES = (".zarr", ".nc")


def write_store(ds: xr.Dataset, path: str | os.PathLike) -> Path:
    """Write ``ds`` to ``.zarr`` (a directory) or ``.nc`` (NetCDF) atomically."""
    target = Path(path)
    if target.suffix not in STORE_SUFFIXES:
        raise StoreError(f"output {str(target)!r} must end in .zarr or .nc")
    if not target.parent.exists():
        raise StoreError(f"output directory {str(target.parent)!r} does not exist")
    try:
        with atomic_output(target) as tmp:
            if target.suffix == ".zarr":
                ds.to_zarr(tmp, mode="w", consolidated=False)
            else:
                ds.to_netcdf(tmp)
    except (OSError, ValueError, TypeError) as exc:  # disk full, unwritable, unencodable
        raise StoreError(f"cannot write map store {str(target)!r}: {exc}") from exc
    return target


def read_store(path: str | os.PathLike) -> xr.Dataset:
    """Load a map store into memory, or a ``StoreError`` naming it."""
    source = Path(path)
    try:
        if source.suffix == ".zarr":
            return xr.open_zarr(source, consolidated=False).load()
        return xr.open_dataset(source).load()
    except (OSError, ValueError, KeyError) as exc:
        raise StoreError(f"cannot read map store {str(source)!r}: {exc}") from None
