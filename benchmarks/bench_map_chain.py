"""Real-time factor of the map-based chain (map engine, basic ECU, cycle driver).

    python benchmarks/bench_map_chain.py

Prints, per case: simulated time, wall time, real-time factor, cost per ECU tick, and
where the time goes (cProfile, top functions by own time) with --profile.
Compiled kernels are cached on disk (Numba cache=True); a warm-up run pays the compile.
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
CASES = {"NEDC": "configs/runs/nedc_warm_map.yaml", "WLTC 3b": "configs/runs/wltc3b_warm_map.yaml"}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--profile", action="store_true", help="print the top functions by own time")
    args = ap.parse_args()
    from engine_sim.config.schema import load_run
    from engine_sim.cosim.loop import simulate
    from engine_sim.cosim.model import build_coupled_model

    t0 = time.perf_counter()
    simulate(build_coupled_model(load_run(REPO / CASES["NEDC"])))  # warm-up: JIT / cache load
    print(f"warm-up (compile or cache load + one NEDC): {time.perf_counter() - t0:.2f} s")
    print(f"{'case':<10}{'simulated [s]':>15}{'wall [s]':>10}{'RTF [-]':>10}{'per tick [us]':>15}")
    for name, rel in CASES.items():
        model = build_coupled_model(load_run(REPO / rel))
        prof = cProfile.Profile() if args.profile else None
        if prof:
            prof.enable()
        res = simulate(model)
        if prof:
            prof.disable()
        ticks = res.recorder.n
        print(f"{name:<10}{res.simulated_s:>15.1f}{res.wall_time_s:>10.2f}{res.real_time_factor:>10.0f}"
              f"{res.wall_time_s / ticks * 1e6:>15.1f}")
        if prof:
            pstats.Stats(prof, stream=sys.stdout).sort_stats("tottime").print_stats(12)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
