"""What the results file's compression costs: the CPU of writing a full run's record, and its size.

    python benchmarks/results_file.py [--repeat 9] [--scenario FILE] [--set PATH=VALUE …]

The record of one run (default configs/full-state.yaml over its 300 s: 30,000 rows) is written
with frictionlab's own writer (frictionlab.store.results.save_run: one dataset per signal, chunks
of 128 KiB, the shuffle filter) under each compression: gzip at levels 1 … 9, lzf, none. For each,
the CPU seconds of the write (median of --repeat, the variants interleaved, so that a change of
the machine's load touches them all alike) and the file's bytes, and both as a ratio to today's
choice (gzip at frictionlab.store.results_writer.GZIP_LEVEL). Prints one JSON object; asserts
nothing.
"""

from __future__ import annotations

import argparse
import json
import statistics
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
VARIANTS = [("gzip", level) for level in range(1, 10)] + [("lzf", None), (None, None)]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default=str(ROOT / "configs" / "full-state.yaml"))
    parser.add_argument("--set", action="append", default=[], help="dotted.path=value")
    parser.add_argument("--repeat", type=int, default=9)
    args = parser.parse_args()

    import frictionlab
    from frictionlab.store import results_writer
    from frictionlab.store.provenance import cpu_model
    from frictionlab.store.results import save_run

    run = frictionlab.simulate(frictionlab.load_scenario(args.scenario, args.set))
    raw = sum(v.nbytes for v in run.signals.values())
    chosen = ("gzip", results_writer.GZIP_LEVEL)
    cpu: dict[tuple, list[float]] = {v: [] for v in VARIANTS}
    size: dict[tuple, int] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(args.repeat):
            for variant in VARIANTS:
                compression, level = variant
                results_writer.GZIP_LEVEL = level or chosen[1]
                path = Path(tmp) / "run.h5"
                start = time.process_time()
                save_run(run, path, force=True, compression=compression)
                cpu[variant].append(time.process_time() - start)
                size[variant] = path.stat().st_size
    results_writer.GZIP_LEVEL = chosen[1]
    median = {v: statistics.median(t) for v, t in cpu.items()}

    def label(variant: tuple) -> str:
        compression, level = variant
        return "none" if compression is None else f"{compression}{'' if level is None else level}"

    print(
        json.dumps(
            {
                "machine": cpu_model(),
                "scenario": Path(args.scenario).name,
                "overrides": args.set,
                "rows": run.rows,
                "raw_bytes": raw,
                "repeat": args.repeat,
                "chosen": label(chosen),
                "variants": {
                    label(v): {
                        "cpu_s": round(median[v], 4),
                        "bytes": size[v],
                        "cpu_to_chosen": round(median[v] / median[chosen], 3),
                        "bytes_to_chosen": round(size[v] / size[chosen], 4),
                    }
                    for v in VARIANTS
                },
            },
            indent=1,
        )
    )


if __name__ == "__main__":
    main()
