"""What the sections of the report share: the presets, the horizon, the runs made so far (each
scenario is simulated once however many sections use it), the figures folder, and the commands
that reproduce each number."""

from __future__ import annotations

import shlex
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeVar

import yaml

from frictionlab.base.errors import UserError
from frictionlab.figures import save_figure
from frictionlab.loop.run import Run
from frictionlab.loop.simulate import simulate
from frictionlab.openloop.estimate import Estimation, estimate
from frictionlab.openloop.signals import load_signal
from frictionlab.scenario.loading import load_yaml, read_text
from frictionlab.scenario.model import Scenario
from frictionlab.scenario.variants import OPEN_LOOP, SIDE_BY_SIDE
from frictionlab.store.scenarios import load_scenario
from frictionlab.store.sources import load_source
from frictionlab.studies.sweep import run_sweep
from frictionlab.studies.sweep.load import Sweep

Notify = Callable[[str], None]
T = TypeVar("T")
IMAGES = Path("img") / "reproduction"  # the figures, beside the report
CLOSED_LOOP = SIDE_BY_SIDE  # the estimators the report compares (open loop: OPEN_LOOP)
SIGNALS = ("sine", "chirp", "sum-of-sines")  # configs/signals/
PRESETS = ("full-state", "no-compensation", "paper", "paper-noisy", "compare-noisy")
# The filter gains the claims fall back on when the noisy k × γ map has no point without a
# diverged seed (frictionlab.report.maps.best_gains): those of configs/compare-noisy.yaml.
GOOD_GAINS = ("estimator.k=100", "estimator.gamma=1000")
LONG = 10  # the long horizon is this many times the short one (300 s → 3000 s)
DURATION = "simulation.duration="
SEEDS = (
    20  # noise seeds of every noisy result (--seeds); the best gains are confirmed on as many more
)


@dataclass
class Context:
    """The inputs of one report and the runs it has made."""

    configs: Path  # the presets (configs/ of the repository)
    out: Path  # the folder of reproduction.md; its figures go to out/IMAGES
    scratch: Path  # a temporary folder (compare's results files), or the one of --keep
    duration: float | None = None  # every scenario's and signal's horizon [s]; None: the presets'
    seeds: int = SEEDS
    workers: int | None = None
    notify: Notify | None = None
    variants_closed: tuple[str, ...] = CLOSED_LOOP
    variants_open: tuple[str, ...] = OPEN_LOOP
    runs: dict[tuple[str, tuple[str, ...]], Run] = field(default_factory=dict)
    estimations: dict[str, Estimation] = field(default_factory=dict)
    sweeps: dict[str, tuple[Sweep, str]] = field(default_factory=dict)
    figures: list[Path] = field(default_factory=list)
    results: dict[str, Any] = field(default_factory=dict)  # studies shared by sections
    # the rule that picks the best gains (frictionlab.report.maps.best_gains, which the report
    # passes in: the maps are made from this context), and its (overrides, why) once asked
    choose_best: Callable[[Context], tuple[tuple[str, ...], str]] | None = None
    best: tuple[tuple[str, ...], str] | None = None
    images: Path = IMAGES  # the figures' folder under `out` (the friction report: img/friction)
    kept: bool = False  # the scratch folder is kept (--keep): its sweeps are resumed

    @property
    def good(self) -> tuple[str, ...]:
        """The filter gains the claims try when the published ones fail: the best of the noisy
        k × γ map (frictionlab.report.maps.best_gains), as estimator overrides."""
        return self._best()[0]

    @property
    def good_reason(self) -> str:
        return self._best()[1]

    def _best(self) -> tuple[tuple[str, ...], str]:
        if self.best is None:
            if self.choose_best is None:
                raise ValueError("Context.choose_best is not set (frictionlab.report.build_report)")
            self.best = self.choose_best(self)
        return self.best

    @property
    def horizon(self) -> float:
        """The short horizon [s]: the report's duration, else the paper preset's (300 s)."""
        if self.duration is not None:
            return min(self.duration, self.scenario("paper").simulation.duration)
        return self.scenario("paper").simulation.duration

    @property
    def long_horizon(self) -> float:
        return LONG * self.horizon

    def check(self) -> None:
        """Every preset and signal spec the report runs is there and valid: errors before any
        run."""
        for name in PRESETS:
            self.scenario(name)
        for name in SIGNALS:
            load_signal(self.signal(name))

    def say(self, message: str) -> None:
        if self.notify is not None:
            self.notify(message)

    def preset(self, name: str) -> Path:
        path = self.configs / f"{name}.yaml"
        if not path.is_file():
            raise UserError(f"{path}: no such preset (the report runs the presets of --configs)")
        return path

    def overrides(self, extra: tuple[str, ...] = ()) -> list[str]:
        """`extra`, then the report's horizon when it has one and `extra` sets none."""
        own = any(e.startswith(DURATION) for e in extra)
        horizon = [] if self.duration is None or own else [f"{DURATION}{self.duration:g}"]
        return [*extra, *horizon]

    def scenario(self, name: str, *extra: str) -> Scenario:

        return load_scenario(self.preset(name), self.overrides(extra))

    def run(self, name: str, *extra: str) -> Run:
        """The run of preset `name` with `extra` overrides (simulated on first use)."""
        key = (name, tuple(extra))
        if key not in self.runs:
            self.say(f"  run {self.command(name, *extra)}")
            self.runs[key] = simulate(self.scenario(name, *extra), notify=self.notify)
        return self.runs[key]

    def seeded(self, name: str, *extra: str, first: int = 1, count: int | None = None) -> list[Run]:
        """The runs of preset `name` with `extra` over the noise seeds first … first + count − 1
        (the report's seeds by default), simulated on first use."""
        count = self.seeds if count is None else count
        return [self.run(name, *extra, f"noise.seed={first + i}") for i in range(count)]

    def study(self, key: str, make: Callable[[], T]) -> T:
        """A result several sections share (made once)."""
        if key not in self.results:
            self.results[key] = make()
        return self.results[key]

    def sweep(
        self,
        key: str,
        name: str,
        grids: list[str],
        extra: tuple[str, ...] = (),
        seeds: int = 1,
        keep: bool = False,
        zip_: bool = False,
        perturb: float | None = None,
    ) -> tuple[Sweep, str]:
        """The sweep of preset `name` (with `extra` overrides) over `grids` with `seeds` noise
        seeds, run on first use by the sweep engine in the scratch folder (`keep`: one results
        file per run there too; `zip_`, `perturb`: as `sweep --zip`, `--perturb`); the sweep and
        the `frictionlab sweep` command that makes it."""
        if key not in self.sweeps:
            folder = self.scratch / "sweeps"
            words = ["frictionlab", "sweep", self.shown(self.preset(name))]
            for g in grids:
                words += ["--grid", g]
            words += self.overrides(extra)
            if zip_:
                words += ["--zip"]
            if seeds > 1:
                words += ["--seeds", str(seeds)]
            if perturb is not None:
                words += ["--perturb", f"{perturb:g}"]
            if keep:
                words += ["--keep-signals", f"runs/{key}"]
            words += ["--out", f"runs/{key}.h5"]
            command = shlex.join(words)
            self.say(f"  sweep {command}")

            def run(force: bool) -> Sweep:
                return run_sweep(
                    self.scenario(name, *extra),
                    grids,
                    seeds=seeds,
                    zip_=zip_,
                    out=folder / f"{key}.h5",
                    keep=folder / key if keep else None,
                    workers=self.workers,
                    force=force,
                    perturb=perturb,
                    command=command,
                )

            try:  # a kept folder's sweep of this same plan resumes; any other starts over
                sweep = run(force=not self.kept)
            except UserError:
                if not self.kept:
                    raise
                sweep = run(force=True)
            self.sweeps[key] = (sweep, command)
        return self.sweeps[key]

    def signal(self, name: str) -> Path:
        path = self.configs / "signals" / f"{name}.yaml"
        if not path.is_file():
            raise UserError(f"{path}: no such signal spec (the report runs configs/signals/)")
        return path

    def signal_shown(self, name: str) -> str:
        return self.shown(self.signal(name))

    def estimation(self, name: str) -> Estimation:
        """The OPEN_LOOP estimators on the signal spec `name` (run on first use), over the
        report's horizon when it has one (the spec's duration replaced)."""
        if name not in self.estimations:
            path = self.signal(name)
            if self.duration is not None:
                path = self._shortened(path)
            self.say(f"  estimate {self.signal_shown(name)} ({len(self.variants_open)} estimators)")
            self.estimations[name] = estimate(load_source(path), list(self.variants_open))
        return self.estimations[name]

    def _shortened(self, path: Path) -> Path:
        """A copy of the signal spec at `path` in the scratch folder, no longer than the report's
        horizon."""
        data = load_yaml(read_text(path, "signal spec"), str(path))
        if not isinstance(data, dict):
            return path  # not a spec: loading it says why
        assert self.duration is not None
        data["duration"] = min(float(data.get("duration", self.duration)), self.duration)
        data.setdefault("name", path.stem)
        copy = self.scratch / "signals" / path.name
        copy.parent.mkdir(parents=True, exist_ok=True)
        copy.write_text(yaml.safe_dump(data, sort_keys=False, allow_unicode=True))
        return copy

    def shown(self, path: Path) -> str:
        """A path as the report's commands write it: relative to the current folder if inside."""
        try:
            return str(path.resolve().relative_to(Path.cwd().resolve()))
        except ValueError:
            return str(path)

    def command(self, name: str, *extra: str) -> str:
        """The `frictionlab run` command that makes the run of preset `name` with `extra`."""
        words = ["frictionlab", "run", self.shown(self.preset(name))]
        for assignment in self.overrides(tuple(extra)):
            words += ["--set", assignment]
        return shlex.join(words)

    def figure(self, name: str, fig) -> str:
        """Save `fig` as out/IMAGES/<name>.png (replacing the report's previous one); its path
        relative to the report, for a markdown image."""
        path = self.out / self.images / f"{name}.png"
        save_figure(fig, path, "png", force=True)
        self.figures.append(path)
        return (self.images / f"{name}.png").as_posix()
