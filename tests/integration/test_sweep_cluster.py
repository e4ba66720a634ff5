"""`vcal sweep` against a real Dask cluster on loopback, resume after a killed client, bad input.

The cluster is one `dask scheduler` and two `dask worker` processes on 127.0.0.1, started
as separate processes (not threads) for this module and always stopped at its end. The
study's clients run as `vcal sweep` subprocesses, as a user would run them.
"""

from __future__ import annotations

import os
import re
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from engine_sim.config import SourceMap, validate_tree
from engine_sim.config.schema import LoadedRun
from engine_sim.cosim.run import execute_run
from engine_sim.results import read_results
from engine_sim.sweep import load_study, read_study
from vcal_cli.main import app

REPO = Path(__file__).resolve().parents[2]
BASE = REPO / "configs" / "runs" / "nedc_warm_map.yaml"
BIN = Path(sys.executable).parent
START_TIMEOUT_S = 60.0   # scheduler up and both workers joined (imports on a loaded 2-core machine)
SWEEP_TIMEOUT_S = 180.0  # one `vcal sweep` subprocess

# 8 variants of 50 s of NEDC (the first ECE-15 hill): 2 lambda targets x 2 masses x 2 auxiliary loads
STUDY_8 = f"""study:
  name: loopback8
  base_run: {BASE}
  overrides:
    run.duration_s: 50
factors:
  - path: ecu.lambda_target
    levels: [0.97, 1.03]
  - path: vehicle.mass_kg
    levels: [1330, 1450]
  - path: run.boundary.auxiliary_torque_Nm
    levels: [0.0, 6.0]
design: {{kind: full_factorial}}
responses: [co2_g_per_km, fuel_l_per_100km, trace_rmsse_kmh, distance_km]
"""


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _stop(procs: list[subprocess.Popen]) -> None:
    for p in procs:
        if p.poll() is None:
            p.terminate()
    for p in procs:
        try:
            p.wait(timeout=15)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait(timeout=15)


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """Address of a loopback scheduler with two single-threaded worker processes."""
    logs = tmp_path_factory.mktemp("dask")
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    procs: list[subprocess.Popen] = []
    handles = []

    def start(args: list[str], log: str) -> None:
        handles.append(open(logs / log, "w"))
        procs.append(subprocess.Popen([str(BIN / "dask"), *args], stdout=subprocess.DEVNULL,
                                      stderr=handles[-1], cwd=logs))

    try:
        start(["scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"], "scheduler.log")
        for k in range(2):
            start(["worker", address, "--nthreads", "1", "--no-nanny", "--no-dashboard", "--name", f"w{k}",
                   "--host", "127.0.0.1", "--death-timeout", "60"], f"worker{k}.log")
        _wait_for_workers(address, 2, START_TIMEOUT_S, procs, logs)
        yield address
    finally:
        _stop(procs[::-1])
        for h in handles:
            h.close()


def _wait_for_workers(address: str, n: int, timeout_s: float, procs, logs: Path) -> None:
    code = ("import sys; from distributed import Client\n"
            f"c = Client({address!r}, timeout={timeout_s})\n"
            f"c.wait_for_workers({n}, timeout={timeout_s}); c.close()\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=2 * timeout_s + 10)
    if r.returncode != 0:
        dead = [p.args[1] for p in procs if p.poll() is not None]
        log = "".join(f.read_text()[-2000:] for f in sorted(logs.glob("*.log")))
        pytest.fail(f"loopback cluster did not start (exited: {dead}): {r.stderr[-2000:]}\n{log}")


def _sweep(*args: str, timeout: float = SWEEP_TIMEOUT_S) -> subprocess.CompletedProcess:
    return subprocess.run([str(BIN / "vcal"), "sweep", *args], capture_output=True, text=True, timeout=timeout)


def _direct_summary(tree: dict, out: Path) -> dict[str, float]:
    """Responses of a direct run (as `vcal run` does it) of one resolved configuration."""
    source = SourceMap(files=[str(BASE)])
    config, models = validate_tree(tree, source)
    return {k: v[0] for k, v in execute_run(LoadedRun(BASE, tree, source, config, models), out).summary.items()}


def test_study_on_a_loopback_cluster_matches_direct_runs(cluster, tmp_path):
    study = tmp_path / "study.yaml"
    study.write_text(STUDY_8)
    shared = tmp_path / "shared"
    r = _sweep(str(study), "-o", str(shared), "--scheduler", cluster, "--workers", "2", "--quiet")
    assert r.returncode == 0, r.stderr
    st = load_study(study)
    table = read_study(shared)
    assert st.n_variants == 8 and table.n_points == 8 and table.status == ["completed"] * 8
    assert len({w for w in table.worker}) == 2, table.worker  # both worker processes ran variants
    identical = 0
    for i, p in enumerate(st.points):
        assert table.hash[i] == p.hash
        direct = _direct_summary(st.trees[p.hash], tmp_path / "direct" / f"{p.hash}.h5")
        for name in st.responses:
            assert table.responses[name][i] == direct[name], (p.values, name)  # identical numbers
            identical += 1
        res = read_results(shared / "runs" / f"{p.hash}.h5")
        assert res.status == "completed" and res.summary == pytest.approx(direct, rel=0, abs=0)
    assert identical == 8 * 4
    lines = (shared / "study.csv").read_text().splitlines()
    assert len(lines) == 9 and lines[0].startswith("point,hash,status,ecu.lambda_target,vehicle.mass_kg,")

    # the same study with the results returned to the client: the same numbers
    returned = tmp_path / "returned"
    r = _sweep(str(study), "-o", str(returned), "--scheduler", cluster, "--return-results", "--quiet")
    assert r.returncode == 0, r.stderr
    table2 = read_study(returned)
    assert table2.hash == table.hash
    for name in st.responses:
        assert table2.responses[name].tolist() == table.responses[name].tolist()
    assert sorted(f.name for f in (returned / "runs").iterdir()) == sorted(f"{h}.h5" for h in st.trees)
    assert all(read_results(f).status == "completed" for f in (returned / "runs").iterdir())


def test_killed_client_resumes_without_recomputing(tmp_path):
    study = tmp_path / "study.yaml"
    study.write_text(STUDY_8.replace("loopback8", "resume8").replace("run.duration_s: 50", "run.duration_s: 80"))
    out = tmp_path / "out"
    runs = out / "runs"
    proc = subprocess.Popen([str(BIN / "vcal"), "sweep", str(study), "-o", str(out), "--workers", "2", "--quiet"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        deadline = time.monotonic() + SWEEP_TIMEOUT_S
        while time.monotonic() < deadline and len(list(runs.glob("*.h5"))) < 2 and proc.poll() is None:
            time.sleep(0.05)
        assert proc.poll() is None, "the study finished before it could be interrupted"
        proc.send_signal(signal.SIGKILL)  # the client dies midway: no clean-up of any kind
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(timeout=30)
        _reap_group(proc.pid)  # the local cluster's worker processes end with their client
    before = {f.name: (f.stat().st_ino, f.stat().st_mtime_ns) for f in runs.glob("*.h5")}
    assert 2 <= len(before) < 8, before
    assert not (out / "study.h5").exists()

    r = _sweep(str(study), "-o", str(out), "--workers", "2")
    assert r.returncode == 0, r.stderr
    m = re.search(r"ran (\d+), skipped (\d+)", r.stderr)
    assert m and int(m.group(2)) == len(before) and int(m.group(1)) == 8 - len(before), r.stderr
    st = load_study(study)
    files = sorted(runs.iterdir())
    assert [f.name for f in files] == sorted(f"{h}.h5" for h in st.trees)  # each variant exactly once, no temp files
    for f in files:
        assert read_results(f).status == "completed"
    after = {f.name: (f.stat().st_ino, f.stat().st_mtime_ns) for f in runs.glob("*.h5") if f.name in before}
    assert after == before  # nothing recomputed
    table = read_study(out)
    assert sorted(table.hash) == sorted(st.trees) and table.status == ["completed"] * 8
    assert sum(w == "" for w in table.worker) == len(before)  # the complete ones were read, not run


def _reap_group(pgid: int) -> None:
    """Wait for the killed client's process group (its local cluster) to be gone."""
    deadline = time.monotonic() + 30.0
    while time.monotonic() < deadline:
        try:
            os.killpg(pgid, 0)
        except ProcessLookupError:
            return
        time.sleep(0.1)
    os.killpg(pgid, signal.SIGKILL)


# --------------------------------------------------------------------------- bad input


def _one_line_exit_2(args: list[str], out: Path) -> str:
    result = CliRunner().invoke(app, ["sweep", *args, "-o", str(out), "-q"])
    assert result.exit_code == 2, result.output
    err = result.stderr.strip()
    assert len(err.splitlines()) == 1 and err.startswith("error: ") and "Traceback" not in result.output, err
    assert not list(out.glob("runs/*.h5")) and not (out / "study.h5").exists()  # nothing ran
    return err


def _line_of(path: Path, needle: str) -> int:
    return next(k for k, line in enumerate(path.read_text().splitlines(), 1) if needle in line)


@pytest.mark.parametrize("case, old, new, needle, message", [
    ("unknown_factor_path", "path: vehicle.mass_kg", "path: vehicle.mass_kilo", "vehicle.mass_kilo",
     "factors.1.path: factor 'vehicle.mass_kilo' is not in the base configuration"),
    ("empty_design", "design: {kind: full_factorial}", "design: {kind: list, variants: []}", "variants: []",
     "design.variants: the design has no variants"),
    ("level_fails_schema", "levels: [1330, 1450]", "levels: [1330, 99]", "levels: [1330, 99]",
     "factors.1.levels.1: level 99 of vehicle.mass_kg fails the run schema: vehicle.mass_kg: must be > 100 (got 99)"),
])
def test_bad_study_is_one_line_exit_2(case, old, new, needle, message, tmp_path):
    study = tmp_path / "study.yaml"
    text = STUDY_8.replace(old, new)
    if case == "empty_design":
        text = text.split("factors:")[0] + "design:" + text.split("design:")[1].replace(old, new)
    study.write_text(text)
    err = _one_line_exit_2([str(study)], tmp_path / "out")
    assert err.startswith(f"error: {study}:{_line_of(study, needle)}: {message}"), err


def test_unreachable_scheduler_is_one_line_exit_2(tmp_path):
    study = tmp_path / "study.yaml"
    study.write_text(STUDY_8)
    address = f"tcp://127.0.0.1:{_free_port()}"  # nothing listens there
    t0 = time.monotonic()
    err = _one_line_exit_2([str(study), "--scheduler", address, "--timeout", "1"], tmp_path / "out")
    assert time.monotonic() - t0 < 30
    assert err.startswith(f"error: cannot reach the Dask scheduler at {address} within 1 s"), err


def test_bad_scheduler_address(tmp_path):
    study = tmp_path / "study.yaml"
    study.write_text(STUDY_8)
    err = _one_line_exit_2([str(study), "--scheduler", "localhost"], tmp_path / "out")
    assert err == "error: --scheduler 'localhost': expected tcp://HOST:PORT"


def test_check_command(tmp_path):
    study = tmp_path / "study.yaml"
    study.write_text(STUDY_8)
    result = CliRunner().invoke(app, ["sweep", "check", str(study)])
    assert result.exit_code == 0, result.output
    assert "full_factorial: 8 design points, 8 variants, 3 factors" in result.stdout
