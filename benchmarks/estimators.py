"""Speed of every registered estimator in the compiled loop, against the `true` oracle.

    python benchmarks/estimators.py [--scenario FILE] [--set path=value] [--repeat 5] [ESTIMATOR ...]

Runs configs/full-state.yaml (300 s at Ts = 1 ms, rk4) with `--set "estimator={kind: KIND}"` (the
estimator's default parameters) for each KIND (default: every registered estimator; an ESTIMATOR
may also be a YAML mapping such as "{kind: adaptive, k: 100, gamma: 2000}"), after a warm-up run
that compiles or loads its kernel. Times are the kernel's own (`Run.wall_time`), best and median of
`--repeat`; the runs are interleaved round by round so that a busy machine slows every estimator
alike. Prints one JSON line per estimator: samples simulated, seconds, samples_per_second, ratio_to_true
(the ratio of seconds per sample to that of `true`; the target is ≤ 1.5) and the run's status (a
diverged run stops early: its figures cover the samples it ran). benchmarks/loop.py times
one estimator end to end and against C. A benchmark, not a test: it asserts nothing.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "estimators",
        nargs="*",
        help="estimator kinds or YAML mappings (default: every registered kind)",
    )
    parser.add_argument("--scenario", default=str(ROOT / "configs" / "full-state.yaml"))
    parser.add_argument("--set", action="append", default=[], help="dotted.path=value")
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()

    from frictionlab.loop.simulate import simulate
    from frictionlab.model.registry import ESTIMATORS
    from frictionlab.store.provenance import cpu_model
    from frictionlab.store.scenarios import load_scenario

    chosen = args.estimators or sorted(ESTIMATORS)
    chosen = ["true"] + [e for e in chosen if e != "true"]
    sections = {e: e if e.lstrip().startswith("{") else f"{{kind: {e}}}" for e in chosen}
    scenarios = {
        e: load_scenario(args.scenario, [*args.set, f"estimator={s}"]) for e, s in sections.items()
    }
    warm = {e: simulate(sc) for e, sc in scenarios.items()}  # compile or load every kernel first
    times: dict[str, list[float]] = {e: [] for e in chosen}
    for _ in range(args.repeat):
        for e, sc in scenarios.items():
            times[e].append(simulate(sc).wall_time)
    best = {e: min(t) for e, t in times.items()}
    median = {e: statistics.median(t) for e, t in times.items()}
    per_sample = {e: best[e] / warm[e].samples for e in chosen}
    median_per_sample = {e: median[e] / warm[e].samples for e in chosen}
    for e in chosen:
        print(
            json.dumps(
                {
                    "estimator": e,
                    "scenario": Path(args.scenario).name,
                    "samples": warm[e].samples,
                    "seconds": round(best[e], 6),
                    "samples_per_second": round(1 / per_sample[e]),
                    "ratio_to_true": round(per_sample[e] / per_sample["true"], 3),
                    "median_seconds": round(median[e], 6),
                    "median_ratio_to_true": round(
                        median_per_sample[e] / median_per_sample["true"], 3
                    ),
                    "repeat": args.repeat,
                    "status": warm[e].status,
                    "cpu": cpu_model(),
                    "load": round(os.getloadavg()[0], 1),
                }
            ),
            flush=True,
        )


if __name__ == "__main__":
    main()
