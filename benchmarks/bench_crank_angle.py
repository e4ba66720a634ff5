"""Cost of the crank-angle engine: working cycles per second and per-step cost.

    python benchmarks/bench_crank_angle.py

Runs the reference engine at steady points (warm, after convergence) and times whole
working cycles of all four cylinders with the manifolds and the turbocharger.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]


def main() -> int:
    from engine_sim.engine.crank_angle import Actuators, CrankAngleEngine, load_engine_params, run_point

    params = load_engine_params(REPO / "configs/engines/ref_2l0_tgdi.yaml")
    t0 = time.perf_counter()
    engine = CrankAngleEngine(params)
    print(f"set-up (property tables from cache or Cantera, kernel compile or cache load): {time.perf_counter() - t0:.2f} s")
    steps = int(round(720.0 / params.numerics.step_deg))
    print(f"crank step {params.numerics.step_deg} deg, {steps} steps per working cycle, {engine.n_cyl} cylinders")
    print(f"{'point':<28}{'ms / 4-cyl cycle':>18}{'cycles/s':>10}{'ns / cyl-step':>15}{'real-time factor':>18}")
    for n, act in ((800.0, Actuators(lift_mm=1.0)), (2000.0, Actuators(lift_mm=3.0)),
                   (2000.0, Actuators(lift_mm=9.9, wastegate=0.3)), (5500.0, Actuators(lift_mm=9.9, wastegate=0.55))):
        run_point(engine, n, act, max_cycles=40)
        omega = n * np.pi / 30.0
        k = 20
        t0 = time.perf_counter()
        for _ in range(k):
            engine.advance(steps, omega)
        dt = (time.perf_counter() - t0) / k
        engine.take_records()
        cycle_s = 120.0 / n
        label = f"{n:.0f} 1/min lift {act.lift_mm:g} wg {act.wastegate:g}"
        print(f"{label:<28}{dt * 1e3:>18.2f}{1 / dt:>10.0f}{dt / (steps * engine.n_cyl) * 1e9:>15.0f}{cycle_s / dt:>18.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
