"""Run configuration: YAML loading with bases, part files, includes and overrides, and
one-line, file-and-line-aware error messages."""

from .errors import ConfigError
from .loader import SourceMap, dump_resolved, format_validation_error, load_config_tree
from .schema import LoadedRun, RunConfig, load_run, validate_tree

__all__ = [
    "ConfigError",
    "SourceMap",
    "load_config_tree",
    "format_validation_error",
    "dump_resolved",
    "LoadedRun",
    "RunConfig",
    "load_run",
    "validate_tree",
]
