"""How long `frictionlab plot` takes on a long run; prints one JSON object.

The paper's noisy example with filter gains that track (configs/paper-noisy.yaml, k = 100,
γ = 1000: 300 s at Ts = 1 ms) saved at every sample (output.every = 1: 300,000 rows). Medians
over --repeat tries of:

- load_s: `load_run` of the results file (HDF5, gzip);
- figure_s: `run_figure` (the panels, each line decimated to its pixel columns);
- save_s: writing the PNG (matplotlib's Agg rendering and the atomic write);
- library_s: load + figure + save, in a process that has imported frictionlab and matplotlib;
- command_s: `frictionlab plot RUN.h5` in a new process, end to end (interpreter start-up and
  imports included); import_s: `python -c "import frictionlab.cli, matplotlib"` alone.

    python benchmarks/plot.py [--repeat N]

Not a timed test: the figures depend on the machine.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()

    from frictionlab import load_run, load_scenario, save_run, simulate
    from frictionlab.figures import run_figure, save_figure

    sc = load_scenario(
        ROOT / "configs" / "paper-noisy.yaml",
        ["estimator.k=100", "estimator.gamma=1000", "output.every=1"],
    )
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        run_path = save_run(simulate(sc), folder / "long.h5")
        times: dict[str, list[float]] = {
            k: [] for k in ("load_s", "figure_s", "save_s", "library_s", "command_s", "import_s")
        }
        for i in range(args.repeat + 1):  # the first is a warm-up (font cache, mathtext parser)
            t0 = time.perf_counter()
            run = load_run(run_path)
            t1 = time.perf_counter()
            fig = run_figure([run])
            t2 = time.perf_counter()
            save_figure(fig, folder / f"long-{i}.png")
            t3 = time.perf_counter()
            cli = [sys.executable, "-m", "frictionlab", "plot", str(run_path), "--force"]
            subprocess.run(cli, check=True, capture_output=True)
            t4 = time.perf_counter()
            imports = [sys.executable, "-c", "import frictionlab.cli, matplotlib.figure"]
            subprocess.run(imports, check=True)
            t5 = time.perf_counter()
            if i == 0:
                continue
            for key, value in zip(times, (t1 - t0, t2 - t1, t3 - t2, t3 - t0, t4 - t3, t5 - t4)):
                times[key].append(value)
        size = (folder / "long.png").stat().st_size
    out = {
        "rows": int(run.rows),
        "signals": len(run.signals),
        "png_bytes": size,
        "repeat": args.repeat,
        **{k: round(statistics.median(v), 3) for k, v in times.items()},
        **{f"{k}_all": [round(x, 3) for x in v] for k, v in times.items()},
    }
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
