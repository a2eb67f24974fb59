"""How long logging a run to Rerun takes, against simulating it; prints one JSON object.

The paper example with the true velocity (configs/full-state.yaml: 300 s at Ts = 1 ms, 300,000
samples), at full rate (output.every = 1) and thinned (every = 10). For each:

- simulate_s: the `simulate` call (kernel already compiled and loaded); loop_s: its loop alone;
- log_s: `log_runs` of the finished run into an .rrd file, until the file is complete
  (send_s: the send_columns calls; flush_s: rerun encoding and writing what was sent);
- live_s: `simulate` with the run streamed in chunks of LIVE_CHUNK_SECONDS to an .rrd (as
  `run --rerun --rrd` does), until the file is complete; live_rrd_bytes: that file's size;
- rrd_bytes: the size of the .rrd of `run --rrd` / `view --rrd` (the log_s file);
- log_over_simulate: log_s / simulate_s, and the same of the medians (the machine's noise shows in
  their difference).

    python benchmarks/rerun.py [--repeat N]

Not a timed test: the figures depend on the machine (docs/viewer.md quotes one).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
# this file is rerun.py: keep its folder off the path, or `import rerun` would import it
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != HERE]
ROOT = HERE.parent


def measure(every: int, folder: Path) -> dict:
    import rerun as rr

    from frictionlab import load_scenario, simulate
    from frictionlab.viewer import LIVE_CHUNK_SECONDS, Live, log_runs

    sc = load_scenario(ROOT / "configs" / "full-state.yaml", [f"output.every={every}"])
    simulate(sc)  # compile / load the kernel
    t0 = time.perf_counter()
    run = simulate(sc)
    simulate_s = time.perf_counter() - t0

    path = folder / f"log-{every}.rrd"
    rec = rr.RecordingStream("frictionlab")
    rec.save(path)
    t0 = time.perf_counter()
    log_runs([run], rec)
    t1 = time.perf_counter()
    rec.flush()
    rec.disconnect()
    t2 = time.perf_counter()

    live_path = folder / f"live-{every}.rrd"
    t3 = time.perf_counter()
    live = Live(sc, rrd=live_path, force=True)
    # chunked as for a viewer (a file alone gets one chunk: that is log_s)
    live_run = simulate(sc, on_chunk=live, chunk_seconds=LIVE_CHUNK_SECONDS)
    live.finish(live_run)
    live_s = time.perf_counter() - t3
    return {
        "every": every,
        "rows": run.rows,
        "signals": len(run.signals) - 1,
        "scalars": int(sum(v.size for k, v in run.signals.items() if k != "time")),
        "simulate_s": round(simulate_s, 4),
        "loop_s": round(run.wall_time, 4),
        "log_s": round(t2 - t0, 4),
        "send_s": round(t1 - t0, 4),
        "flush_s": round(t2 - t1, 4),
        "live_s": round(live_s, 4),
        "rrd_bytes": os.path.getsize(path),
        "live_rrd_bytes": os.path.getsize(live_path),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="take the fastest of N (default 3)")
    args = parser.parse_args()
    import numba
    import rerun

    from frictionlab.store.provenance import cpu_model

    out = {
        "machine": {
            "python": platform.python_version(),
            "cpus": os.cpu_count(),
            "rerun_sdk": rerun.__version__,
            "numba": numba.__version__,
            "cpu": cpu_model(),
            "load": round(os.getloadavg()[0], 1),
        },
        "scenario": "configs/full-state.yaml (300 s, Ts = 1 ms)",
        "results": [],
    }
    with tempfile.TemporaryDirectory(prefix="frictionlab-bench-") as tmp:
        for every in (1, 10):
            trials = [measure(every, Path(tmp)) for _ in range(max(args.repeat, 1))]
            best = min(trials, key=lambda r: r["log_s"])
            best["live_s"] = min(r["live_s"] for r in trials)
            best["simulate_s"] = min(r["simulate_s"] for r in trials)
            best["loop_s"] = min(r["loop_s"] for r in trials)
            best["log_median_s"] = statistics.median(r["log_s"] for r in trials)
            best["simulate_median_s"] = statistics.median(r["simulate_s"] for r in trials)
            best["log_over_simulate"] = round(best["log_s"] / best["simulate_s"], 3)
            best["log_over_simulate_median"] = round(
                best["log_median_s"] / best["simulate_median_s"], 3
            )
            out["results"].append(best)
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
