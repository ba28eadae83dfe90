"""Files in and out: atomic writes, map stores (Zarr, NetCDF), JSON documents, trajectory
CSV files. Parses user files as data (no eval, exec or pickle)."""
