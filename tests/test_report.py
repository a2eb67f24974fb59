"""The reproduction report (`frictionlab report`): every section on a short horizon, figures that
exist, numbers that come from the runs (an edited preset changes them), bad input as one line."""

import math
import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from frictionlab.loop.run import Run
from frictionlab.loop.simulate import simulate
from frictionlab.report import build_report, claims, criteria, measures
from frictionlab.store.scenarios import load_scenario
from tests.conftest import CONFIGS, invoke

SECTIONS = (
    "## The paper's claims",
    "### The lab's additions",
    "## Figures of the paper's example",
    "## Lyapunov functions as signals",
    "## Beyond the paper",
    "### Filter gains: the k × γ map over 5 s",
    "### The filter's step: the map with `estimator.discretisation: exact`",
    "### How long it keeps tracking: 5 s against 50 s",  # the long horizon is 10 × --duration
    "### The best gains found: k = ",
    "### Fast time-varying signals (open loop)",
    "### The fuzzy basis approximation",
    "### Noise: its power across sample times, and where it enters",
    "### Leakage and dead zone",
    "#### Leakage (estimator.leakage)",
    "#### Dead zone (estimator.deadzone)",
    "## Velocity estimators compared",
    "### Closed loop",
    "### Each estimator at its best",
    "### Open loop",
    "## On an encoder",
    "### What each part of the rig costs",
    "### Resolution × sample time",
    "## How this report was made",
)


def claim_rows(text: str) -> list[list[str]]:
    """The claim table's rows, split into cells (an escaped \\| is not a separator)."""
    table = text.split("## The paper's claims", 1)[1].split("\n## ", 1)[0]
    rows = [line for line in table.splitlines() if re.match(r"^\| \d+ \|", line)]
    return [[c.strip() for c in re.split(r"(?<!\\)\|", row)[1:-1]] for row in rows]


# ------------------------------------------------------------------ the measures


def _run(**signals) -> Run:
    run = Run("name: test\n", status="ok")
    run.signals = {k: np.asarray(v, dtype=float) for k, v in signals.items()}
    run.rows = len(run.signals["time"])
    return run


def test_measures_on_known_signals():
    t = np.linspace(0, 200, 2001)
    truth = 3 * np.sin(0.1 * t)
    run = _run(time=t, truth=truth, estimate=truth * 1.05, ramp=0.5 * t)
    mask, start = measures.window(run, 100.0)
    assert start == 100.0 and mask.sum() == (t >= 100).sum()
    # 5 % too large everywhere: rms(x̂ − x)/rms(x) = 0.05 exactly
    assert measures.relative_error(run, "estimate", "truth", mask) == pytest.approx(0.05)
    assert measures.value_at(run, "ramp", 150.05) == pytest.approx(75.0)  # at or before
    assert measures.growth_rate(run, "ramp", 100, 200) == pytest.approx(0.5)
    assert measures.peak(run, "truth", mask) == pytest.approx(3.0, rel=1e-3)
    # a horizon shorter than the transient is judged whole
    whole, used = measures.window(run, 500.0)
    assert used == 0.0 and whole.all()


def test_claims_judge_a_diverged_run_as_failing(make_scenario):
    run = simulate(make_scenario("paper", "simulation.duration=5"))
    ok, text = criteria.follows(run, "position", "position_ref", "y_d")
    assert not ok and text == f"diverged at t = {run.diverged_at:.4g} s"


def test_gains_label():
    assert criteria.gains(("estimator.k=100", "estimator.gamma=1000")) == "k = 100, γ = 1000"


# ------------------------------------------------------------------ the report


@pytest.fixture(scope="module")
def short_report(tmp_path_factory):
    """The whole report on a 5 s horizon, through the command (2 seeds, in this process: the
    sweeps' worker pools are tested in test_sweep_processes)."""
    out = tmp_path_factory.mktemp("docs")
    result = invoke(
        "report",
        "--out",
        out,
        "--configs",
        CONFIGS,
        "--duration",
        "5",
        "--seeds",
        "2",
        "--workers",
        "1",
        "--quiet",
    )
    assert result.exit_code == 0, result.stderr
    return out, (out / "reproduction.md").read_text(), result


@pytest.mark.slow
def test_report_has_every_section_and_its_figures(short_report):
    out, text, result = short_report
    assert result.stdout.startswith(f"wrote {out / 'reproduction.md'} and 8 figures")
    positions = [text.index(s) for s in SECTIONS]
    assert positions == sorted(positions)  # in order
    assert "--duration 5 --seeds 2 --workers 1" in text  # the command that made it…
    assert re.search(r"Made by `frictionlab report [^`]*` in \d+ s", text)  # …and its time
    rows = claim_rows(text)
    assert [int(r[0]) for r in rows] == list(range(1, 17))
    for row in rows:
        assert len(row) == 6 and row[5].startswith(("**holds**", "**fails**", "**undecided")), row
        assert "frictionlab " in row[3]  # a command for every claim
    for row in rows[:13]:  # the paper's words, quoted, and where they stand
        assert row[1].startswith("“") and re.search(r"” \((Sec\.|Abstract)", row[1]), row[1]
    assert "Theorem" not in text.split("## Figures")[0]  # the paper states none (Sec. 4.2)
    assert "Figs. 4–5" not in text and "(Sec. 4.3, Fig. 5)" in rows[10][1]
    assert "C. Canudas de Wit and S. S. Ge" in rows[12][1]
    images = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", text)
    assert len(images) == 8
    for image in images:
        data = (out / image).read_bytes()
        assert data.startswith(b"\x89PNG") and len(data) > 20_000
    assert "`adaptive:gamma=1000,k=100,leakage=1`" in text.split("### Closed loop")[1]
    assert "sum-of-sines: lag [ms]" in text


@pytest.mark.slow
def test_report_numbers_are_the_runs_numbers(short_report):
    _, text, _ = short_report
    paper = simulate(load_scenario(CONFIGS / "paper.yaml", ["simulation.duration=5"]))
    full = simulate(load_scenario(CONFIGS / "full-state.yaml", ["simulation.duration=5"]))
    pd = simulate(load_scenario(CONFIGS / "no-compensation.yaml", ["simulation.duration=5"]))
    rows = claim_rows(text)
    assert f"diverged at t = {paper.diverged_at:.4g} s" in rows[6][2]
    a, b = full.metrics["rms_error"], pd.metrics["rms_error"]
    assert f"rms_error {a:.3g} m over the horizon, against {b:.3g} m" in rows[12][2]


@pytest.mark.slow
def test_a_noisy_verdict_is_recomputed_from_independent_runs(short_report):
    """Row 8 (y tracks y_d, noisy): the t interval over the seeds 1, 2 of the best gains, from
    runs made here and scipy's t quantile, and the verdict it gives against 10 % of rms(y_d)."""
    from scipy.stats import t as student

    _, text, _ = short_report
    k, g = re.search(r"### The best gains found: k = (\S+), γ = (\S+)\n", text).groups()
    rel = []
    for seed in (1, 2):
        sc = load_scenario(
            CONFIGS / "paper-noisy.yaml",
            [
                "simulation.duration=5",
                f"estimator.k={k}",
                f"estimator.gamma={g}",
                f"noise.seed={seed}",
            ],
        )
        run = simulate(sc)
        assert not run.diverged
        s = run.signals
        e = s["position_ref"] - s["position"]
        rel.append(np.sqrt(np.mean(e * e)) / np.sqrt(np.mean(s["position_ref"] ** 2)))
    mean, sd = np.mean(rel), np.std(rel, ddof=1)
    half = student.ppf(0.975, 1) * sd / np.sqrt(2)
    low, high = mean - half, mean + half
    verdict = "holds" if high < 0.1 else "fails" if low >= 0.1 else "undecided at 2 seeds"
    row = claim_rows(text)[7]
    share = lambda x: f"{100 * x:.3g} %"  # noqa: E731
    assert f"{share(mean)} [{share(low)}, {share(high)}] (n = 2, 95 %)" in row[2]
    if verdict == "holds":
        assert "holds only with the best gains found" in row[5]
    else:
        assert f"with k = {k}, γ = {g}: {verdict}" in row[5], (verdict, row[5])


def test_an_edited_preset_changes_the_report(tmp_path):
    """Nothing is typed in: give the paper's filter another γ and the claim table follows."""
    configs = tmp_path / "configs"
    shutil.copytree(CONFIGS, configs)
    preset = configs / "paper.yaml"
    text = preset.read_text()
    assert "  gamma: 0.5 " in text
    preset.write_text(text.replace("  gamma: 0.5 ", "  gamma: 0.7 "))

    def table(folder):
        report = build_report(
            tmp_path / folder,
            configs=folder_configs[folder],
            duration=5.0,
            seeds=2,
            workers=1,
            sections=[claims.section],
            variants_open=("adaptive",),
        )
        return claim_rows(report.text)

    folder_configs = {"before": CONFIGS, "after": configs}
    before, after = table("before"), table("after")
    run = simulate(load_scenario(preset, ["simulation.duration=5"]))
    published = simulate(load_scenario(CONFIGS / "paper.yaml", ["simulation.duration=5"]))
    assert run.diverged and run.diverged_at != published.diverged_at
    assert f"γ = 0.7: diverged at t = {run.diverged_at:.4g} s" in after[6][2]
    assert f"γ = 0.5: diverged at t = {published.diverged_at:.4g} s" in before[6][2]
    assert before[12][2] == after[12][2]  # [3]'s full-state row does not read paper.yaml
    assert (tmp_path / "after" / "reproduction.md").read_text().count("γ = 0.7") >= 1


def test_report_bad_input_is_one_line(tmp_path):
    a_file = tmp_path / "file"
    a_file.write_text("x")
    cases = [
        (("--configs", tmp_path / "none"), "no such folder of presets"),
        (("--configs", tmp_path), "no such preset"),
        (("--duration", "-1"), "--duration must be > 0"),
        (("--seeds", "1"), "--seeds must be >= 2"),
        (("--out", a_file), "is a file; give the folder of the report"),
    ]
    for args, expected in cases:
        result = invoke("report", "--out", tmp_path / "docs", "--quiet", *args)
        assert result.exit_code == 2, (args, result.stdout, result.stderr)
        lines = result.stderr.strip().splitlines()
        assert len(lines) == 1 and expected in lines[0], (args, lines)
        assert "Traceback" not in result.stderr
    assert not (tmp_path / "docs" / "reproduction.md").exists()


def test_a_quick_report_never_replaces_the_full_one(tmp_path, monkeypatch):
    """`report --duration 20` (the documented quick run) goes to runs/report-<time>/ and says so;
    only the full run (no --duration, the default seeds) or an explicit --out writes docs/."""
    from frictionlab.cli.report import FULL_REPORT, SEEDS, folder

    monkeypatch.chdir(tmp_path)
    assert folder(None, None, SEEDS) == (FULL_REPORT, "")
    assert folder(tmp_path / "mine", 20.0, SEEDS) == (tmp_path / "mine", "")
    for quick in ((20.0, SEEDS), (None, SEEDS + 1)):
        where, note = folder(None, *quick)
        assert where.parent == Path("runs") and where.name.startswith("report-")
        assert f"writing to {where}/, not docs/" in note


def test_judged_window_names_the_transient(make_scenario):
    run = simulate(make_scenario("full-state", "simulation.duration=150"))
    mask, where = criteria.judged(run)
    assert where == "t ≥ 100 s"
    assert math.isclose(run.signals["time"][mask][0], 100.0)


# ------------------------------------------------------------------ part B: the maps


@pytest.fixture(scope="module")
def noisy_map(tmp_path_factory):
    """The noisy k × γ map of the report at --duration 5 --seeds 2, run here independently."""
    from frictionlab.report.maps import GRIDS
    from frictionlab.studies.sweep import run_sweep

    sc = load_scenario(
        CONFIGS / "paper-noisy.yaml", ["metrics.steady_after=0", "simulation.duration=5"]
    )
    out = tmp_path_factory.mktemp("sweeps") / "kg.h5"
    return run_sweep(sc, GRIDS, seeds=2, out=out, workers=1).table


@pytest.mark.slow
def test_best_gains_are_the_best_of_the_noisy_map(short_report, noisy_map):
    """The rule, applied here to the sweep's own table: the lowest mean error over the seeds
    among the points where no seed diverged."""
    _, text, _ = short_report
    t = noisy_map
    by = t.groupby(["estimator.k", "estimator.gamma"])
    clean = by.filter(lambda g: (g["status"] != "diverged").all())
    means = clean.groupby(["estimator.k", "estimator.gamma"])["rms_error_steady"].mean()
    k, g = means.idxmin()
    assert f"### The best gains found: k = {k:g}, γ = {g:g}" in text
    assert f"{len(means)} points of the noisy k × γ map where no seed diverged over 5 s" in text
    rows = claim_rows(text)  # the claims try the same gains
    assert f"k = {k:g}, γ = {g:g}: " in rows[6][2]


@pytest.mark.slow
def test_map_counts_follow_the_criterion(short_report, noisy_map):
    """ "n of 54 points track": no seed diverged and the 95 % t interval of the mean error lies
    below 10 % of rms(y_d) over the window; "m are undecided": it straddles it — counted here
    from an independent sweep, scipy's t quantile and y_d = 3 sin(0.02 π t) on [0, 5] s."""
    from scipy.stats import t as student

    _, text, _ = short_report
    t = noisy_map
    tt = np.linspace(0, 5, 200001)
    limit = criteria.FOLLOWS * float(np.sqrt(np.mean((3 * np.sin(0.02 * np.pi * tt)) ** 2)))
    points = t.groupby(["estimator.k", "estimator.gamma"])
    holds = undecided = 0
    for _, g in points:
        if (g["status"] == "diverged").any():
            continue
        x = g["rms_error_steady"].to_numpy()
        half = student.ppf(0.975, x.size - 1) * x.std(ddof=1) / np.sqrt(x.size)
        holds += x.mean() + half < limit
        undecided += x.mean() - half < limit <= x.mean() + half
    assert f"**Noise std 0.01 m**: {holds} of 54 points track" in text
    assert f"{undecided} are undecided at 2 seeds" in text
    assert f"i.e. {limit:.3g} m" in text


def test_an_edited_noise_changes_the_findings(tmp_path):
    """Nothing is typed in beyond the paper either: double the noise of paper-noisy.yaml and the
    maps, the best gains and the dead zone's values (multiples of σ) follow."""
    from frictionlab.report import findings, robust

    configs = tmp_path / "configs"
    shutil.copytree(CONFIGS, configs)
    preset = configs / "paper-noisy.yaml"
    text = preset.read_text()
    assert "std: 0.01" in text
    preset.write_text(text.replace("std: 0.01", "std: 0.02"))

    def sections(folder, where):
        report = build_report(
            tmp_path / folder,
            configs=where,
            duration=2.0,
            seeds=2,
            workers=1,
            sections=[findings.gain_maps, robust.section],
        )
        return report.text

    before, after = sections("before", CONFIGS), sections("after", configs)
    assert "with noise std 0.01 m" in before and "with noise std 0.02 m" in after
    assert "--grid estimator.deadzone=0,0.01,0.02,0.03,0.05" in before
    assert "--grid estimator.deadzone=0,0.02,0.04,0.06,0.1" in after
    table = lambda s: s.split("half width of the 95 % t interval over")[1].split("####")[0]  # noqa: E731
    assert table(before) != table(after)


def test_map_windows_and_the_reference_rms(make_scenario):
    """The maps judge t ≥ steady_after (from 0 below it) over T and 10 T, against rms(y_d)
    there: 3 sin(0.02 π t) over whole periods has rms 3/√2."""
    from frictionlab.report.maps import reference_rms, window_overrides

    sc = make_scenario("paper")
    assert window_overrides(sc, 300.0, False) == ((), (100.0, 300.0))
    assert window_overrides(sc, 300.0, True) == (("simulation.duration=3000",), (100.0, 3000.0))
    assert window_overrides(sc, 5.0, True) == (
        ("simulation.duration=50", "metrics.steady_after=0"),
        (0.0, 50.0),
    )
    assert reference_rms(sc, 100.0, 300.0) == pytest.approx(3 / math.sqrt(2), rel=1e-6)


def test_robustness_verdict_follows_the_rows():
    from frictionlab.report.robust import verdict

    def row(value, diverged, tracks, growth=0.001, first=math.nan):
        return dict(value=value, runs=5, diverged=diverged, tracks=tracks, growth=growth,
                    first=first)  # fmt: skip

    base = row(0, 5, False, first=1017.0)
    cured = verdict("leakage", [], [base, row(0.1, 0, True), row(1, 0, True, 0.5)], 3000)
    assert cured.startswith("without it 5 of 5 seeds diverge within 3000 s")
    assert "**leakage = 0.1, 1 cures it**" in cured and "bounded with 0.1" in cured
    survives = verdict("deadzone", [], [base, row(0.01, 0, False)], 3000)
    assert "**deadzone does not cure it**: with 0.01 every seed runs 3000 s" in survives
    fails = verdict("deadzone", [], [base, row(0.01, 5, False, first=2.2), row(0.02, 1, False,
                    first=1568.0)], 3000)  # fmt: skip
    assert "between 2.2 s and 1568 s" in fails
