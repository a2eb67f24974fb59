"""Sweep throughput against the cost of the runs themselves: does a point cost what a run costs?

The paper's example (configs/paper.yaml, 300 s at 1 kHz) over a 6 × 6 grid of (estimator.k,
estimator.gamma), noise-free and with noise std 0.01 m. For each grid the script measures, in
this one process:

- `run_seconds`: the mean wall time of `frictionlab.simulate` over the grid's 36 scenarios, run
  one after the other here (a diverged point stops early and costs less: the grid's own mean is
  the fair baseline); `ideal_points_per_s` = cores ÷ run_seconds;
- the sweep with the local executor (a pool of `cores` spawned workers) and with a Dask
  LocalCluster of `cores` single-threaded worker processes (started before the timing, as a
  user's cluster would be): `points_per_s` end to end (plan, worker start-up, kernel loads, the
  sweep file), and `steady_points_per_s` once every worker has finished its first point,
  (N − w) ÷ (t_N − t_w) for the arrival times t_i of the outcomes and w workers;
- `ratio` = points_per_s ÷ ideal, and `steady_ratio` likewise.

Prints one JSON object. Usage: python benchmarks/sweep.py [--cores N] [--repeat R]
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

K = "estimator.k=1,3,10,30,100,300"
GAMMA = "estimator.gamma=0.5,10,100,1000,3000,10000"


def serial_seconds(plan) -> float:
    """Mean wall time of simulate() over the plan's rows, one after the other in this process."""
    from frictionlab.simulate import simulate

    times = []
    for row in plan.rows:
        sc = plan.scenario(row)
        start = time.perf_counter()
        simulate(sc)
        times.append(time.perf_counter() - start)
    return statistics.fmean(times)


def timed_sweep(sc, folder: Path, workers: int, **kwargs) -> dict:
    from frictionlab.sweep import sweep

    arrivals: list[float] = []
    start = time.perf_counter()
    result = sweep(
        sc,
        [K, GAMMA],
        out=folder / f"sweep-{time.time_ns()}.h5",
        on_outcome=lambda row, o: arrivals.append(time.perf_counter()),
        workers=workers if kwargs.get("executor", "local") == "local" else None,
        **kwargs,
    )
    total = time.perf_counter() - start
    n, w = len(arrivals), workers
    steady = (n - w) / (arrivals[-1] - arrivals[w - 1]) if n > w else float("nan")
    return {
        "seconds": total,
        "points_per_s": n / total,
        "steady_points_per_s": steady,
        "first_outcome_after_s": arrivals[0] - start,
        "diverged": int((result.table["status"] == "diverged").sum()),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cores", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--repeat", type=int, default=3, help="sweeps per executor (median)")
    args = parser.parse_args()

    from frictionlab.config import load_scenario
    from frictionlab.sweep.grid import parse_grid
    from frictionlab.sweep.plan import build
    from frictionlab.sweep.worker import warm

    out: dict = {"cores": args.cores, "grid": [K, GAMMA], "repeat": args.repeat, "grids": {}}
    cluster = None
    try:
        import distributed

        cluster = distributed.LocalCluster(
            n_workers=args.cores,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
            silence_logs=logging.ERROR,
        )
    except ImportError:
        out["dask"] = "not installed (pip install -e '.[dask]')"
    try:
        with tempfile.TemporaryDirectory() as tmp:
            folder = Path(tmp)
            for label, overrides in (("noise-free", []), ("noise 0.01", ["noise.std=0.01"])):
                sc = load_scenario(ROOT / "configs" / "paper.yaml", overrides)
                plan = build(sc, [parse_grid(K), parse_grid(GAMMA)])
                warm(plan.kernels.values())  # compiled before any timing
                run = serial_seconds(plan)
                ideal = args.cores / run
                entry: dict = {"run_seconds": run, "ideal_points_per_s": ideal}
                executors = [("local", {})]
                if cluster is not None:
                    executors.append(
                        ("dask", {"executor": "dask", "scheduler": cluster.scheduler_address})
                    )
                for name, kwargs in executors:
                    runs = [
                        timed_sweep(sc, folder, args.cores, **kwargs) for _ in range(args.repeat)
                    ]
                    pick = {k: statistics.median(r[k] for r in runs) for k in runs[0]}
                    pick["ratio"] = pick["points_per_s"] / ideal
                    pick["steady_ratio"] = pick["steady_points_per_s"] / ideal
                    entry[name] = pick
                out["grids"][label] = entry
    finally:
        if cluster is not None:
            cluster.close()
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
