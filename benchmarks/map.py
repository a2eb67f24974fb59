"""The paper's (k, γ) map, in batches of the batched kernel and point by point: the same rows, and
what each costs.

    python benchmarks/map.py [--points N] [--workers 2] [--lanes 128] [--scenario FILE]

The map of docs/reproduction.md's part B at full size: configs/paper-noisy.yaml (300 s at 1 kHz,
noise 0.01 m, seed 1) over k = log:1:1000:100 × γ = log:1:1e4:100, 10,000 points, run as a
`frictionlab sweep` runs it (the engine, a local pool of --workers processes, the sweep file),
once with batches of --lanes points (frictionlab.loop.batched) and once point by point
(--lanes 0), one after the other in this run. `--points N` takes N points of the map drawn at
random (a quick look; the map's share of diverging points is kept on average).

For each: the wall time, the CPU seconds of this process and its workers (start-up, kernel
loads, the sweep file included), points per second of wall and per CPU second; then the ratios
between the two (CPU and wall, from this one run), and whether every row of the two sweep files
is the same bits (but the wall time). Prints one JSON object, with the machine, its cores and its
load average over each part (the machine may be shared: the CPU ratio depends on it less than
the wall ratio). Asserts nothing.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
K, GAMMA = "estimator.k=log:1:1000:100", "estimator.gamma=log:1:10000:100"


def cpu_seconds() -> float:
    """CPU seconds (user + system) of this process and of its children that have ended."""
    own = resource.getrusage(resource.RUSAGE_SELF)
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def axes(count: int | None):
    """The map's two axes (their product), or `count` of its points drawn at random (zipped)."""
    from frictionlab.studies.sweep.grid import Axis, parse_grid

    k, gamma = parse_grid(K), parse_grid(GAMMA)
    if count is None:
        return [k, gamma], False
    rng = np.random.default_rng(2008)
    chosen = rng.choice(len(k.values) * len(gamma.values), size=count, replace=False)
    ks = tuple(k.values[i // len(gamma.values)] for i in sorted(chosen))
    gs = tuple(gamma.values[i % len(gamma.values)] for i in sorted(chosen))
    return [Axis(k.path, ks, spec=K), Axis(gamma.path, gs, spec=GAMMA)], True


def timed(scenario, grids, zip_: bool, out: Path, workers: int, lanes: int) -> dict:
    from frictionlab.studies.sweep import run_sweep

    load, cpu, start = os.getloadavg()[0], cpu_seconds(), time.perf_counter()
    sweep = run_sweep(scenario, grids, zip_=zip_, out=out, workers=workers, lanes=lanes)
    wall, cpu = time.perf_counter() - start, cpu_seconds() - cpu
    n = len(sweep.table)
    return {
        "wall_s": round(wall, 2),
        "cpu_s": round(cpu, 2),
        "points_per_s": round(n / wall, 2),
        "points_per_cpu_s": round(n / cpu, 2),
        "load_average_1min": [round(load, 1), round(os.getloadavg()[0], 1)],
        "diverged": int((sweep.table["status"] == "diverged").sum()),
    }


def same_rows(a: Path, b: Path) -> bool:
    import h5py

    with h5py.File(a) as fa, h5py.File(b) as fb:
        ra, rb = fa["rows"][()], fb["rows"][()]
    names = [n for n in ra.dtype.names if n != "wall_time"]
    return len(ra) == len(rb) and all(
        np.ascontiguousarray(ra[n]).tobytes() == np.ascontiguousarray(rb[n]).tobytes()
        for n in names
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default=str(ROOT / "configs" / "paper-noisy.yaml"))
    parser.add_argument("--points", type=int, default=None, help="N random points of the map")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--lanes", type=int, default=None, help="points per batch")
    args = parser.parse_args()

    import frictionlab
    from frictionlab.loop.batched import LANES
    from frictionlab.store.provenance import cpu_model
    from frictionlab.studies.sweep import run_sweep

    scenario = frictionlab.load_scenario(args.scenario)
    lanes = LANES if args.lanes is None else args.lanes
    grids, zip_ = axes(args.points)
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        # both kernels compiled (or loaded) before anything is timed
        warm = [g.__class__(g.path, g.values[:2], spec=g.spec) for g in grids]
        run_sweep(scenario, warm, zip_=True, out=folder / "warm.h5", workers=1, lanes=lanes)
        run_sweep(scenario, warm, zip_=True, out=folder / "warm0.h5", workers=1, lanes=0)
        batched = timed(scenario, grids, zip_, folder / "batched.h5", args.workers, lanes)
        alone = timed(scenario, grids, zip_, folder / "alone.h5", args.workers, 0)
        identical = same_rows(folder / "batched.h5", folder / "alone.h5")
    points = len(grids[0].values) if zip_ else len(grids[0].values) * len(grids[1].values)
    print(
        json.dumps(
            {
                "machine": cpu_model(),
                "cpus": os.cpu_count(),
                "scenario": Path(args.scenario).name,
                "map": f"{K} x {GAMMA}" if not zip_ else f"{points} random points of it",
                "points": points,
                "workers": args.workers,
                "lanes": lanes,
                "batched": batched,
                "point_by_point": alone,
                "cpu_ratio": round(alone["cpu_s"] / batched["cpu_s"], 2),
                "wall_ratio": round(alone["wall_s"] / batched["wall_s"], 2),
                "rows_identical_but_wall_time": identical,
            },
            indent=1,
        )
    )
    sys.stdout.flush()


if __name__ == "__main__":
    main()
