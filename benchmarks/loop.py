"""Speed of the compiled loop: configs/full-state.yaml (300 s at Ts = 1 ms, rk4), best and median of 5.

    python benchmarks/loop.py [--estimator KIND] [--scenario FILE] [--repeat 5] [--c]

Prints one JSON line {"samples", "seconds", "samples_per_second", ...}. `seconds` is the kernel's
own time (`Run.wall_time`: the loop, after the compiled code is loaded); `end_to_end_seconds` is a
whole `frictionlab run` in a new process (start-up, validation, kernel load, loop, HDF5 write).
With --c, the same loop written in plain C (benchmarks/loop.c) is compiled with `cc -O2` and timed
too, and the ratio is printed. A benchmark, not a test: it asserts nothing.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent


def time_c(repeat: int) -> list[float] | None:
    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        return None
    with tempfile.TemporaryDirectory() as tmp:
        exe = Path(tmp) / "loop"
        subprocess.run([cc, "-O2", "-o", str(exe), str(HERE / "loop.c"), "-lm"], check=True)
        runs = [
            float(
                subprocess.run(
                    [str(exe)], capture_output=True, text=True, check=True
                ).stdout.split()[0]
            )
            for _ in range(repeat)
        ]
    return runs


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default=str(ROOT / "configs" / "full-state.yaml"))
    parser.add_argument("--estimator", default=None, help="estimator kind (its default parameters)")
    parser.add_argument("--set", action="append", default=[], help="dotted.path=value")
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--c", action="store_true", help="also time the plain C loop")
    args = parser.parse_args()

    import frictionlab
    from frictionlab.scenario.loading import validate
    from frictionlab.scenario.model import Scenario
    from frictionlab.store.provenance import cpu_model
    from frictionlab.store.scenarios import load_scenario

    scenario = load_scenario(args.scenario, args.set)
    if args.estimator:
        data = scenario.to_dict()
        data["estimator"] = {"kind": args.estimator}
        scenario = validate(data, f"--estimator {args.estimator}")
    if not isinstance(scenario, Scenario):
        raise SystemExit("not a scenario")
    frictionlab.simulate(scenario)  # warm-up: compile or load the kernel
    times = [frictionlab.simulate(scenario).wall_time for _ in range(args.repeat)]
    best, median = min(times), statistics.median(times)
    n = scenario.simulation.samples
    figures = {
        "scenario": Path(args.scenario).name,
        "estimator": scenario.estimator.kind_key,
        "samples": n,
        "seconds": round(best, 6),
        "median_seconds": round(median, 6),
        "samples_per_second": round(n / best),
        "repeat": args.repeat,
        "cpu": cpu_model(),
        "load": round(os.getloadavg()[0], 1),
    }

    with tempfile.TemporaryDirectory() as tmp:
        cmd = [
            sys.executable,
            "-m",
            "frictionlab",
            "run",
            args.scenario,
            "--quiet",
            "--force",
            "--out",
            str(Path(tmp) / "bench.h5"),
        ]
        for s in args.set:
            cmd += ["--set", s]
        if args.estimator:
            cmd += ["--set", f"estimator={{kind: {args.estimator}}}"]
        subprocess.run(cmd, check=True)  # make sure this exact kernel is cached
        start = time.perf_counter()
        subprocess.run(cmd, check=True)
        figures["end_to_end_seconds"] = round(time.perf_counter() - start, 3)

    if args.c:
        c_times = time_c(args.repeat)
        if c_times is not None:
            figures["c_seconds"] = round(min(c_times), 6)
            figures["c_median_seconds"] = round(statistics.median(c_times), 6)
            figures["ratio_to_c"] = round(best / min(c_times), 3)
            figures["median_ratio_to_c"] = round(median / statistics.median(c_times), 3)
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
