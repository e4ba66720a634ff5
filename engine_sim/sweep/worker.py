"""What a Dask worker does with one variant: validate, simulate, write, report responses.

:func:`run_variant` is the task function. It needs only the installed package: the
variant travels as its resolved tree. With ``outdir`` set (a folder the worker shares with
the client) it writes ``<outdir>/runs/<hash>.h5`` itself; with ``outdir=None`` it writes
to a private temporary folder and returns the file's bytes for the client to store.
Every outcome is returned as a plain dict (:func:`run_variant`); an exception in the
model is caught and returned as status ``error``, so one variant never stops the others.
"""

from __future__ import annotations

import os
import socket
import tempfile
import time
from pathlib import Path
from typing import Any

__all__ = ["run_variant", "record_from_file", "RESULT_STATUSES"]

#: statuses of a variant whose results file exists (a rerun skips them)
RESULT_STATUSES = ("completed", "failed")


def _first_line(text: str) -> str:
    line = text.strip().splitlines()[0] if text.strip() else ""
    return line[:500]


def run_variant(task: dict[str, Any]) -> dict[str, Any]:
    """Run one variant (the Dask task function).

    Parameters
    ----------
    task : dict
        ``hash``, ``tree`` (resolved configuration), ``base_path``, ``input_hashes``,
        ``responses`` (KPI names), ``outdir`` (shared folder, or None to return the file).

    Returns
    -------
    dict
        ``hash``, ``status`` (completed, failed: the simulation stopped and its results
        were kept; error: no results file), ``error``, ``responses`` (name -> value),
        ``units``, ``task_wall_s`` (time in this function [s]), ``worker`` (host:pid),
        and ``h5`` (the file's bytes) when ``outdir`` is None.
    """
    t0 = time.perf_counter()
    h = task["hash"]
    record: dict[str, Any] = {"hash": h, "status": "error", "error": "", "responses": {}, "units": {},
                              "worker": f"{socket.gethostname()}:{os.getpid()}"}
    tmpdir = None
    try:
        from engine_sim.config import SourceMap, validate_tree
        from engine_sim.config.schema import LoadedRun
        from engine_sim.cosim.run import execute_run

        if task["outdir"] is None:
            tmpdir = tempfile.TemporaryDirectory(prefix="vcal-variant-")
            target = Path(tmpdir.name) / f"{h}.h5"
        else:
            target = Path(task["outdir"]) / "runs" / f"{h}.h5"
        tree = task["tree"]
        source = SourceMap(files=[str(task["base_path"])])
        config, models = validate_tree(tree, source)
        run = LoadedRun(Path(task["base_path"]), tree, source, config, models, dict(task["input_hashes"]))
        out = execute_run(run, target)
        record["status"] = out.result.status
        record["error"] = "" if out.ok else _first_line(out.result.reason)
        record["responses"] = {r: float(out.summary[r][0]) if r in out.summary else float("nan")
                               for r in task["responses"]}
        record["units"] = {r: out.summary[r][1] for r in task["responses"] if r in out.summary}
        if tmpdir is not None:
            record["h5"] = target.read_bytes()
    except Exception as exc:  # recorded, never raised: the other variants go on
        record["status"] = "error"
        record["error"] = f"{type(exc).__name__}: {_first_line(str(exc))}"
    finally:
        if tmpdir is not None:
            tmpdir.cleanup()
    record["task_wall_s"] = time.perf_counter() - t0
    return record


def record_from_file(path: Path, h: str, responses: list[str]) -> dict[str, Any] | None:
    """The record of an existing, complete results file of variant ``h``, else None.

    Complete means: it reads as a vcal results file, its status is completed or failed,
    and its resolved configuration hashes to ``h`` (a file of another configuration, or
    a damaged one, is recomputed).
    """
    import yaml

    from engine_sim.results import read_results

    from .study import variant_hash

    if not path.is_file():
        return None
    try:
        res = read_results(path)
        tree = yaml.safe_load(res.config_yaml)
    except Exception:  # unreadable or damaged: recompute
        return None
    if res.status not in RESULT_STATUSES or not isinstance(tree, dict) or variant_hash(tree) != h:
        return None
    return {"hash": h, "status": res.status, "error": "" if res.status == "completed" else _first_line(str(res.meta.get("reason", ""))),
            "responses": {r: res.summary.get(r, float("nan")) for r in responses},
            "units": {r: res.summary_units[r] for r in responses if r in res.summary_units},
            "worker": "", "task_wall_s": float("nan"), "skipped": True}
