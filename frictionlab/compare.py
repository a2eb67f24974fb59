"""Run one scenario once per estimator variant (and per noise seed), in parallel; tabulate.

Each run is the scenario with its estimator section replaced by the variant's ({kind, **fields}),
validated like any scenario; a noisy scenario (noise.std > 0) with `seeds = N` runs the seeds
noise.seed … noise.seed + N − 1, a noise-free one runs once. Runs go to worker processes started
with 'spawn' (numba and fork do not mix), which receive the scenario as YAML text and write their
own results file; the parent compiles each kernel first, so workers load it from the disk cache.

Aggregates over seeds (`Row.stats`): mean and sample standard deviation (ddof = 1; NaN for one
value) over the runs that did NOT diverge, NaN values (an empty steady window) ignored; `diverged`
counts the others, whose `diverged_at` is averaged the same way. A variant whose runs all diverged
has NaN metrics: a diverged run's metrics (kept in its file) cover only the samples before the
blow-up and would not compare with the others.
"""

from __future__ import annotations

import math
import multiprocessing
import os
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from frictionlab.errors import UserError
from frictionlab.files import stamped_path
from frictionlab.formatting import json_number as _clean
from frictionlab.scenario import Scenario
from frictionlab.variants import Variant, parse_variants, with_variant

COLUMNS = (
    "rms_error",
    "rms_error_steady",
    "rms_velocity_error",
    "rms_friction_error",
    "control_variation",
)

Notify = Callable[[str], None]


@dataclass
class RunResult:
    """One finished run: which variant and seed, its results file, status and metrics."""

    variant: Variant
    seed: int | None
    path: Path
    status: str
    diverged_at: float
    samples: int
    wall_time: float
    metrics: dict[str, float]

    @property
    def diverged(self) -> bool:
        return self.status == "diverged"

    def summary(self) -> dict:
        return {
            "estimator": self.variant.label,
            "seed": self.seed,
            "output": str(self.path),
            "status": self.status,
            "diverged_at": _clean(self.diverged_at),
            "samples": self.samples,
            "wall_time": self.wall_time,
            "metrics": {k: _clean(v) for k, v in self.metrics.items()},
        }


@dataclass
class Row:
    """A variant's runs (one per seed) and their aggregates."""

    variant: Variant
    runs: list[RunResult] = field(default_factory=list)

    @property
    def diverged(self) -> int:
        return sum(r.diverged for r in self.runs)

    @property
    def status(self) -> str:
        if len(self.runs) == 1:
            return self.runs[0].status
        return f"{self.diverged}/{len(self.runs)} diverged" if self.diverged else "ok"

    def stats(self, metric: str) -> tuple[float, float]:
        """(mean, std) of `metric` over the runs that did not diverge (see the module docstring)."""
        if metric == "diverged_at":
            return _mean_std([r.diverged_at for r in self.runs if r.diverged])
        return _mean_std([r.metrics.get(metric, math.nan) for r in self.runs if not r.diverged])

    def summary(self) -> dict:
        mean_std = lambda m: dict(zip(("mean", "std"), map(_clean, self.stats(m))))  # noqa: E731
        return {
            "estimator": self.variant.label,
            "kind": self.variant.kind,
            "params": self.variant.params,
            "status": self.status,
            "runs": len(self.runs),
            "diverged": self.diverged,
            "diverged_at": mean_std("diverged_at"),
            "metrics": {m: mean_std(m) for m in self.runs[0].metrics} if self.runs else {},
        }


@dataclass
class Comparison:
    """What `compare` returns: the base scenario, the folder, the seeds, one Row per variant."""

    scenario: Scenario
    folder: Path
    seeds: list[int | None]
    rows: list[Row]
    notes: list[str] = field(default_factory=list)

    @property
    def runs(self) -> list[RunResult]:
        """Every run, in variant then seed order (their `path`s are the results files)."""
        return [r for row in self.rows for r in row.runs]

    def summary(self) -> dict:
        """The table as JSON-able data (NaN → None)."""
        return {
            "scenario": self.scenario.name,
            "folder": str(self.folder),
            "seeds": self.seeds,
            "notes": self.notes,
            "table": [row.summary() for row in self.rows],
            "runs": [r.summary() for r in self.runs],
        }


def _mean_std(values: Iterable[float]) -> tuple[float, float]:
    a = np.asarray([v for v in values if not math.isnan(v)], dtype=float)
    if a.size == 0:
        return math.nan, math.nan
    return float(a.mean()), float(a.std(ddof=1)) if a.size > 1 else math.nan


def default_folder(name: str, root: str | Path = "runs") -> Path:
    """runs/compare-<name>-<YYYYMMDD-HHMMSS>/, with -2, -3 … when that folder exists."""
    return stamped_path(f"compare-{name}", root, suffix="")


MAX_SEEDS = 10_000  # runs per variant: a results file each


def seed_list(scenario: Scenario, seeds: int) -> list[int | None]:
    """noise.seed … noise.seed + seeds − 1 for a noisy scenario; [None] (run once) if noise-free."""
    if seeds > MAX_SEEDS:
        raise UserError(f"--seeds must be <= {MAX_SEEDS:,} (got {seeds:,}): one results file each")
    if seeds < 1:
        raise UserError(f"--seeds must be >= 1 (got {seeds})")
    if scenario.noise.std == 0:
        return [None]
    return [scenario.noise.seed + i for i in range(seeds)]


def plan(
    scenario: Scenario, variants: list[Variant], seeds: list[int | None], folder: Path
) -> list[tuple[Variant, int | None, Scenario, Path]]:
    """(variant, seed, validated scenario, results path) of every run; errors before any run."""
    base = scenario.to_dict()
    runs = []
    for variant in variants:
        checked = with_variant(base, variant)
        for seed in seeds:
            data = checked.to_dict()
            if seed is not None:
                data["noise"] = {**data["noise"], "seed": seed}
            sc = Scenario.model_validate(data)
            suffix = f"-seed{seed}" if seed is not None and len(seeds) > 1 else ""
            runs.append((variant, seed, sc, folder / f"{scenario.name}-{variant.slug}{suffix}.h5"))
    return runs


def _run_one(text: str, where: str, path: str, force: bool) -> dict:
    """Worker: simulate the scenario in `text` into its results file (streamed, as `run` does),
    return its summary."""
    from frictionlab.config import scenario_from_text
    from frictionlab.experiment import run_to_file

    run = run_to_file(scenario_from_text(text, where), path, force=force)
    return {
        "status": run.status,
        "diverged_at": run.diverged_at,
        "samples": run.samples,
        "wall_time": run.wall_time,
        "metrics": dict(run.metrics),
    }


def warm_up(scenarios: Iterable[Scenario], notify: Notify | None = None) -> None:
    """Compile (or load) each distinct kernel once, here, by simulating one sample of it."""
    from frictionlab.simulate import kernel_key, simulate

    done = set()
    for sc in scenarios:
        key = kernel_key(sc)
        if key in done:
            continue
        done.add(key)
        sim = sc.simulation.model_copy(update={"duration": sc.simulation.sample_time})
        simulate(sc.model_copy(update={"simulation": sim}), notify=notify)


def compare(
    scenario: Scenario,
    specs: Sequence[str | Variant],
    *,
    folder: str | Path | None = None,
    seeds: int = 1,
    workers: int | None = None,
    force: bool = False,
    notify: Notify | None = None,
    on_run: Callable[[RunResult], None] | None = None,
) -> Comparison:
    """Run `scenario` once per variant (and seed) in worker processes; one results file per run.

    `specs`: `KIND[:key=value,…]` strings or `Variant`s. `folder`: where the files go (default
    `default_folder`). `workers`: processes (default min(runs, cpu count); 1 runs here, in this
    process). `on_run(result)` is called in this process as each run finishes (any order); the
    returned `Comparison` lists every run in variant order with its results file's path.
    """
    from frictionlab.config import scenario_text
    from frictionlab.files import check_writable

    if workers is not None and workers < 1:
        raise UserError(f"--workers must be >= 1 (got {workers})")
    variants = parse_variants(specs)
    seed_values = seed_list(scenario, seeds)
    folder = Path(folder) if folder is not None else default_folder(scenario.name)
    todo = plan(scenario, variants, seed_values, folder)
    for *_, path in todo:
        check_writable(path, force)
    from frictionlab.metrics import steady_note

    sim = scenario.simulation
    steady = steady_note(scenario.metrics.steady_after, sim.samples, sim.sample_time)
    notes = [steady] if steady else []
    if seeds > 1 and seed_values == [None]:
        notes.append(
            f"noise-free scenario (noise.std = 0): each variant runs once; --seeds {seeds} "
            "would repeat identical runs"
        )
    rows = {v.slug: Row(v) for v in variants}
    result = Comparison(scenario, folder, seed_values, list(rows.values()), notes)
    warm_up((sc for _, _, sc, _ in todo), notify)
    folder.mkdir(parents=True, exist_ok=True)

    workers = min(len(todo), os.cpu_count() or 1) if workers is None else workers
    finished: dict[int, RunResult] = {}

    def done(i: int, out: dict) -> None:
        variant, seed, _, path = todo[i]
        finished[i] = RunResult(variant, seed, path, **out)
        if on_run is not None:
            on_run(finished[i])

    jobs = [
        (scenario_text(sc), f"{path.name}:scenario", str(path), force) for _, _, sc, path in todo
    ]
    if workers == 1:
        for i, job in enumerate(jobs):
            done(i, _run_one(*job))
    else:
        context = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=workers, mp_context=context) as pool:
            futures = {pool.submit(_run_one, *job): i for i, job in enumerate(jobs)}
            try:
                for future in as_completed(futures):
                    done(futures[future], future.result())
            except BaseException:
                pool.shutdown(wait=True, cancel_futures=True)
                raise
    for i in sorted(finished):
        rows[todo[i][0].slug].runs.append(finished[i])
    return result


def show(
    result: Comparison,
    *,
    spawn: bool = False,
    connect: str | None = None,
    rrd=None,
    force: bool = False,
    notify: Notify | None = None,
) -> None:
    """The runs of a comparison overlaid in a Rerun viewer and/or an .rrd, each named after its
    scenario, variant and seed."""
    from frictionlab.results import load_run
    from frictionlab.viewer import show_runs

    name = result.scenario.name
    titles = [
        f"{name} {r.variant.label}" + (f" seed {r.seed}" if r.seed is not None else "")
        for r in result.runs
    ]
    runs = [load_run(r.path) for r in result.runs]
    show_runs(
        runs, spawn=spawn, connect=connect, rrd=rrd, force=force, notify=notify, titles=titles
    )
