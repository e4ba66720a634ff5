"""Results room: the HDF5 results file and the KPIs."""

from .h5 import SCHEMA_VERSION, ResultsError, ResultsFile, read_results, read_timeseries, write_results
from .kpi import compute_summary, target_traction_energy_J

__all__ = ["SCHEMA_VERSION", "ResultsError", "ResultsFile", "compute_summary", "read_results",
           "read_timeseries", "target_traction_energy_J", "write_results"]
