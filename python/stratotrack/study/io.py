"""Writing and reading study datasets: netCDF (``.nc``, the h5netcdf engine) or zarr
(``.zarr``), chosen by the file name."""

from __future__ import annotations

import os

__all__ = ["write_dataset", "open_dataset"]


def _engine(path: str) -> str:
    if path.endswith(".zarr"):
        return "zarr"
    if path.endswith(".nc"):
        return "h5netcdf"
    raise ValueError(f"invalid path = {path!r}: must end in .nc (netCDF) or .zarr")


def write_dataset(ds, path) -> str:
    """Write ``ds`` to ``path`` (``.nc`` or ``.zarr``), replacing an existing file."""
    path = os.fspath(path)
    engine = _engine(path)
    if engine == "zarr":
        ds.to_zarr(path, mode="w")
    else:
        ds.to_netcdf(path, engine=engine)
    return path


def open_dataset(path):
    """Read a dataset written by :func:`write_dataset` (loaded into memory)."""
    import xarray as xr

    path = os.fspath(path)
    engine = _engine(path)
    with xr.open_dataset(path, engine=engine) as ds:
        return ds.load()
