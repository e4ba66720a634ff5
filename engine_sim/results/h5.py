"""The results file: one self-describing HDF5 file per run.

Layout (``schema_version`` attribute on the root)::

    /meta        attrs: status, reason, created, wall_time_s, real_time_factor,
                        vcal_version, python, numpy, h5py, run_name, config_file
                 datasets: config_yaml (the resolved configuration), models (YAML:
                        kind -> model name and summary), input_hashes (YAML: file -> sha256)
    /timeseries  one dataset per signal on the ECU grid, attrs units, description
    /cycles      per cylinder and working cycle records (engines that produce them)
    /crank       crank-angle traces for requested windows (engines that produce them)
    /summary     one scalar dataset per KPI, attrs units, description

Files are written under a temporary name in the target folder and renamed at the end,
so an earlier result is never half-overwritten.
"""

from __future__ import annotations

import datetime as _dt
import platform
from dataclasses import dataclass, field
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Mapping

import h5py
import numpy as np
import yaml

from engine_sim.atomic import atomic_path

SCHEMA_VERSION = "1.0"


def _version(pkg: str) -> str:
    try:
        return version(pkg)
    except PackageNotFoundError:
        return "unknown"


def write_datasets(group, items, compression_level: int = 0) -> None:
    """Datasets with ``units`` and ``description`` attributes in an HDF5 group.

    items : iterable of (name, values, unit, description); scalars become scalar datasets,
    arrays are chunked and (with compression_level > 0) gzip-compressed.
    """
    for name, values, unit, desc in items:
        arr = np.asarray(values, dtype=np.float64)
        opts = {}
        if arr.ndim >= 1 and arr.size:
            opts["chunks"] = (min(arr.shape[0], 65536),) + arr.shape[1:]
            if compression_level:
                opts.update(compression="gzip", compression_opts=compression_level, shuffle=True)
        d = group.create_dataset(name, data=arr if arr.ndim else float(arr), **opts)
        d.attrs["units"] = unit
        d.attrs["description"] = desc


def write_results(
    path: str | Path,
    *,
    status: str,
    reason: str,
    config_yaml: str,
    models: Mapping[str, Mapping[str, str]],
    input_hashes: Mapping[str, str],
    timeseries: Mapping[str, tuple[np.ndarray, str, str]],
    summary: Mapping[str, tuple[float, str, str]],
    attrs: Mapping[str, object] | None = None,
    compression_level: int = 4,
    cycles: Mapping[str, tuple[np.ndarray, str, str]] | None = None,
    crank: Mapping[str, tuple[np.ndarray, str, str]] | None = None,
) -> Path:
    """Write a results file atomically (temporary file + rename). Returns the path."""
    path = Path(path)
    with atomic_path(path) as tmp, h5py.File(tmp, "w") as f:
        f.attrs["schema_version"] = SCHEMA_VERSION
        f.attrs["format"] = "vcal results"
        meta = f.create_group("meta")
        meta.attrs["status"] = status
        meta.attrs["reason"] = reason
        meta.attrs["created"] = _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")
        meta.attrs["vcal_version"] = _version("vcal")
        meta.attrs["python"] = platform.python_version()
        meta.attrs["numpy"] = np.__version__
        meta.attrs["h5py"] = h5py.__version__
        for k, v in (attrs or {}).items():
            meta.attrs[k] = v
        meta.create_dataset("config_yaml", data=config_yaml)
        meta.create_dataset("models", data=yaml.safe_dump(dict(models), sort_keys=True))
        meta.create_dataset("input_hashes", data=yaml.safe_dump(dict(input_hashes), sort_keys=True))
        write_datasets(f.create_group("timeseries"),
                       ((n, v, u, d) for n, (v, u, d) in timeseries.items()), compression_level)
        write_datasets(f.create_group("cycles"),
                       ((n, v, u, d) for n, (v, u, d) in (cycles or {}).items()), compression_level)
        write_datasets(f.create_group("crank"),
                       ((n, v, u, d) for n, (v, u, d) in (crank or {}).items()), compression_level)
        write_datasets(f.create_group("summary"), ((n, v, u, d) for n, (v, u, d) in summary.items()))
    return path


@dataclass
class ResultsFile:
    """Contents of a results file, as plain Python and NumPy objects."""

    path: Path
    schema_version: str
    meta: dict
    config_yaml: str
    models: dict
    timeseries: dict[str, np.ndarray]
    units: dict[str, str]
    summary: dict[str, float]
    summary_units: dict[str, str]
    cycles: dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def status(self) -> str:
        return self.meta.get("status", "unknown")

    def dataframe(self):
        """The time series as a pandas DataFrame indexed by time (needs pandas)."""
        import pandas as pd

        cols = {k: v for k, v in self.timeseries.items() if k != "time_s"}
        return pd.DataFrame(cols, index=pd.Index(self.timeseries["time_s"], name="time_s"))


class ResultsError(ValueError):
    """A file that is not a vcal results file, or of an unknown schema version."""


def read_results(path: str | Path) -> ResultsFile:
    """Read a results file written by :func:`write_results`."""
    path = Path(path)
    try:
        f = h5py.File(path, "r")
    except (OSError, FileNotFoundError) as exc:
        raise ResultsError(f"{path}: cannot open as HDF5 ({exc})") from None
    with f:
        if f.attrs.get("format") != "vcal results":
            raise ResultsError(f"{path}: not a vcal results file")
        sv = str(f.attrs["schema_version"])
        if sv.split(".")[0] != SCHEMA_VERSION.split(".")[0]:
            raise ResultsError(f"{path}: schema version {sv}, this vcal reads {SCHEMA_VERSION}")
        meta = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in f["meta"].attrs.items()}
        dec = lambda d: d[()].decode() if isinstance(d[()], bytes) else str(d[()])  # noqa: E731
        ts = {k: f["timeseries"][k][()] for k in f["timeseries"]}
        units = {k: f["timeseries"][k].attrs["units"] for k in f["timeseries"]}
        summ = {k: float(f["summary"][k][()]) for k in f["summary"]}
        summ_units = {k: f["summary"][k].attrs["units"] for k in f["summary"]}
        cyc = {k: f["cycles"][k][()] for k in f["cycles"]} if "cycles" in f else {}
        return ResultsFile(path, sv, meta, dec(f["meta"]["config_yaml"]), yaml.safe_load(dec(f["meta"]["models"])),
                           ts, units, summ, summ_units, cyc)


def read_timeseries(path: str | Path) -> dict[str, np.ndarray]:
    """The time series of a results file as arrays (name -> values on the 10 ms grid)."""
    return read_results(path).timeseries
