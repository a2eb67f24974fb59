"""What a whole `frictionlab run` costs in CPU, and how much of it is the libraries' start-up.

    python benchmarks/startup.py [--repeat 10] [--scenario configs/paper.yaml]

Each variant is a fresh process, timed by its CPU seconds (user + system, from the kernel's
account of the child), with a warm cache (the kernel compiled and numba's cache on disk; the
files in the page cache): the median of --repeat, the variants interleaved (A B C … A B C …) so
that the machine's load touches them alike. Variants:

- `python`: the interpreter alone (`-c pass`);
- `floor`: `import numpy, numba, h5py`, what any run of the compiled loop imports;
- `run`: `frictionlab run SCENARIO --out … -q --force`, the whole command;
- `run, numba's BLAS probe as it was`: the same command with numba's probe run first, as numba
  runs it (importing scipy.linalg): what frictionlab.loop.blas_probe saves;
- `run, numba's own cache load`: the same command with the kernel loaded from numba's cache by
  numba itself, which refreshes its CPU target first: what frictionlab.loop.cache_load saves;
- `run, no bytecode of frictionlab`: the same command with no `__pycache__` in frictionlab's
  folders and `PYTHONDONTWRITEBYTECODE=1`, so that every module of frictionlab is compiled from
  its source at each start — what an editable install costs where that variable is set (some
  container images set it; pip compiles the dependencies' bytecode when it installs them, but an
  editable install has none of frictionlab's). `run` itself has frictionlab's bytecode (written
  before the first round); the folders are left as they were found.

The paper's preset diverges at 2.37 s: its loop is ~1 ms, so its run is all start-up. Prints one
JSON object with the machine and its load average; asserts nothing.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RUN = "import sys; from frictionlab.entry import main; sys.argv = ['frictionlab', *sys.argv[1:]]; main()"
AS_IT_WAS = "import numba.np.arraymath; " + RUN  # numba's probe first: scipy.linalg imported
# numba's own load of the cached kernel, its CPU target refreshed first
NUMBA_LOAD = "import frictionlab.loop.cache_load as c; c.load = lambda *_: False; " + RUN


def cpu_of(argv: list[str], env: dict[str, str] | None = None) -> float:
    """CPU seconds (user + system) of one child process running `argv` (with `env` added to the
    environment)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run(
        argv, check=True, stdout=subprocess.DEVNULL, cwd=ROOT, env={**os.environ, **(env or {})}
    )
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def bytecode_folders() -> list[Path]:
    """frictionlab's `__pycache__` folders."""
    return sorted((ROOT / "frictionlab").rglob("__pycache__"))


def drop_bytecode() -> None:
    """Remove frictionlab's bytecode: its next start compiles every module from its source."""
    for folder in bytecode_folders():
        shutil.rmtree(folder, ignore_errors=True)


def write_bytecode() -> None:
    """Compile frictionlab's modules to bytecode (what Python does on import unless told not to)."""
    import compileall

    compileall.compile_dir(str(ROOT / "frictionlab"), quiet=1)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default=str(ROOT / "configs" / "paper.yaml"))
    parser.add_argument("--repeat", type=int, default=10)
    args = parser.parse_args()

    from frictionlab.store.provenance import cpu_model

    py = sys.executable
    with tempfile.TemporaryDirectory() as tmp:
        command = ["run", args.scenario, "--out", str(Path(tmp) / "run.h5"), "-q", "--force"]
        variants = {
            "python": [py, "-c", "pass"],
            "floor": [py, "-c", "import numpy, numba, h5py"],
            "run": [py, "-c", RUN, *command],
            "run, numba's BLAS probe as it was": [py, "-c", AS_IT_WAS, *command],
            "run, numba's own cache load": [py, "-c", NUMBA_LOAD, *command],
        }
        no_bytecode = "run, no bytecode of frictionlab"
        variants[no_bytecode] = variants["run"]
        had_bytecode = bool(bytecode_folders())
        cpu_of(variants["run"])  # the kernel compiled and cached, if it was not
        load: tuple[float, ...] = os.getloadavg()
        times: dict[str, list[float]] = {name: [] for name in variants}
        write_bytecode()  # every variant but one runs with it
        try:
            for _ in range(args.repeat):
                for name, argv in variants.items():
                    if name == no_bytecode:
                        drop_bytecode()
                        times[name].append(cpu_of(argv, {"PYTHONDONTWRITEBYTECODE": "1"}))
                        write_bytecode()
                    else:
                        times[name].append(cpu_of(argv))
        finally:  # the folders as they were found
            if had_bytecode:
                write_bytecode()
            else:
                drop_bytecode()
        load = tuple(round((a + b) / 2, 1) for a, b in zip(load, os.getloadavg()))
    median = {name: statistics.median(t) for name, t in times.items()}
    print(
        json.dumps(
            {
                "machine": cpu_model(),
                "cpus": os.cpu_count(),
                "load_average_1_5_15_min": load,
                "scenario": Path(args.scenario).name,
                "repeat": args.repeat,
                "cpu_seconds_median": {k: round(v, 3) for k, v in median.items()},
                "cpu_seconds_min": {k: round(min(t), 3) for k, t in times.items()},
                "blas_probe_saves": round(
                    median["run, numba's BLAS probe as it was"] - median["run"], 3
                ),
                "cache_load_saves": round(median["run, numba's own cache load"] - median["run"], 3),
                "bytecode_saves": round(median[no_bytecode] - median["run"], 3),
            },
            indent=1,
        )
    )


if __name__ == "__main__":
    main()
