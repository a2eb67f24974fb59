"""The numbers the README and docs/ print that the code computes, checked against what it computes.

A printed number is right when the measured value, rounded once to the printed number's last digit,
gives it: |measured − printed| ≤ half a unit of that digit (`printed`). Where a doc repeats a number
of the generated report (docs/reproduction.md, too long a study to re-run here), the two printed
numbers must agree: their half-unit intervals overlap, as two roundings of one value do (`agree`).

Sources, cheapest first: the golden results (tests/golden/*.json, which tests/test_golden.py checks
against fresh runs), a few short runs here (open loop, or closed loop to a divergence or over
300 s), and docs/reproduction.md (`frictionlab report`).
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")
REPORT = (ROOT / "docs" / "reproduction.md").read_text(encoding="utf-8")
ESTIMATORS_PAGE = (ROOT / "docs" / "estimators.md").read_text(encoding="utf-8")

NUMBER = re.compile(r"[−-]?(?:\d{1,3}(?:,\d{3})+|\d+)(?:\.\d+)?(?:e[−-]?\d+)?")


def parse(text: str) -> tuple[float, float]:
    """A printed number: (its value, half a unit of its last digit)."""
    text = text.replace("−", "-").replace(",", "")
    mantissa, _, exponent = text.partition("e")
    decimals = len(mantissa.partition(".")[2])
    scale = 10.0 ** int(exponent or 0)
    return float(text), 0.5 * 10.0**-decimals * scale


def numbers(cell: str) -> list[str]:
    """The printed numbers of a table cell or a phrase, in order."""
    return NUMBER.findall(cell.replace("*", ""))


def printed(text: str, measured: float | None, what: str) -> None:
    """`text` is `measured` rounded once to its last digit."""
    assert measured is not None and math.isfinite(measured), (what, text, measured)
    value, half = parse(text)
    assert abs(measured - value) <= half * (1 + 1e-9), (
        f"{what}: the doc prints {text}, measured {measured:.8g}"
    )


def agree(a: str, b: str, what: str) -> None:
    """Two printed numbers that can be roundings of one value."""
    (x, hx), (y, hy) = parse(a), parse(b)
    assert abs(x - y) <= (hx + hy) * (1 + 1e-9), f"{what}: {a} here, {b} in the report"


def tables(text: str) -> list[tuple[str, list[str], list[list[str]]]]:
    """Every Markdown table of `text`: (the last non-blank line before it, header, rows)."""
    out, lines, i = [], text.splitlines(), 0
    while i < len(lines):
        if lines[i].lstrip().startswith("|") and i + 1 < len(lines) and "---" in lines[i + 1]:
            before = next((s.strip() for s in reversed(lines[:i]) if s.strip()), "")
            rows, j = [], i + 2
            while j < len(lines) and lines[j].lstrip().startswith("|"):
                rows.append(cells(lines[j]))
                j += 1
            out.append((before, cells(lines[i]), rows))
            i = j
        else:
            i += 1
    return out


def cells(line: str) -> list[str]:
    return [c.strip() for c in re.split(r"(?<!\\)\|", line.strip())[1:-1]]


def table(text: str, header_start: str, before: str = "") -> tuple[list[str], list[list[str]]]:
    """The one table whose header starts with `header_start` (and whose preceding line holds
    `before`)."""
    found = [
        (h, r) for b, h, r in tables(text) if " | ".join(h).startswith(header_start) and before in b
    ]
    assert len(found) == 1, (header_start, before, len(found))
    return found[0]


def golden(name: str) -> dict:
    return json.loads((ROOT / "tests" / "golden" / f"{name}.json").read_text(encoding="utf-8"))


# ---------------------------------------------------------------- the checks themselves


def test_printed_means_rounded_once():
    """The checks fail on a stale last digit and on a double rounding."""
    printed("0.0403", 0.040334, "x")
    printed("6.9e8", 6.85009e8, "x")
    printed("2,370", 2370.4, "x")
    printed("−0.5", -0.5003, "x")
    with pytest.raises(AssertionError):
        printed("0.0405", 0.040334, "x")  # issue 22's stale levant figure
    with pytest.raises(AssertionError):
        printed("0.045", 0.04448, "x")  # 0.04448 → 0.0445 → 0.045: rounded twice
    agree("399.3", "399", "x")
    with pytest.raises(AssertionError):
        agree("0.0405", "0.04033", "x")


# ---------------------------------------------------------------- README, from the golden results


def test_readme_presets_table_is_the_golden_results():
    header, rows = table(README, "preset | estimator | status")
    columns = {name.split(" ")[0]: i for i, name in enumerate(header)}
    assert len(rows) == 5
    for row in rows:
        preset = re.search(r"`([\w-]+)\.yaml`", row[0])[1]
        result = golden(f"run-{preset}")
        assert row[columns["status"]].strip("*") == result["status"], preset
        if result["diverged_at"] is None:
            assert row[columns["diverged_at"]] == "—"
        else:
            printed(numbers(row[columns["diverged_at"]])[0], result["diverged_at"], preset)
        for metric in (
            "rms_error",
            "rms_error_steady",
            "rms_velocity_error",
            "control_variation",
        ):
            cell, measured = row[columns[metric]], result["metrics"][metric]
            if measured is None:
                assert cell == "—", (preset, metric)
                continue
            printed(numbers(cell)[0], measured, f"{preset} {metric}")
            if "(to " in cell:  # a diverged run's metric covers the samples up to its end
                printed(numbers(cell)[1], result["diverged_at"], f"{preset} {metric} span")


def test_readme_full_state_against_pd():
    """'rms_error 0.0731, 13× below the same PD gains without compensation (0.974)'."""
    full = golden("run-full-state")["metrics"]["rms_error"]
    pd = golden("run-no-compensation")["metrics"]["rms_error"]
    phrase = re.search(r"rms_error (\S+), (\d+)× below .*?\((\S+)\)", README, re.S)
    assert phrase, "the README's full-state sentence"
    printed(phrase[1], full, "full-state rms_error")
    printed(phrase[2], pd / full, "PD ÷ full state")
    printed(phrase[3], pd, "PD rms_error")


def test_readme_chirp_table_is_the_golden_estimates():
    _, rows = table(README, "estimator | rms_error [m/s] | max_error")
    result = golden("estimate-chirp")["estimates"]
    assert len(rows) == 8
    for row in rows:
        label = re.match(r"`([^`]+)`", row[0])[1]
        m = result[label]
        printed(row[1], m["rms_error"], f"{label} rms_error")
        printed(row[2], m["max_error"], f"{label} max_error")
        if m["lag"] is None:
            assert "beyond" in row[3], label
        else:
            printed(row[3], m["lag"], f"{label} lag")


# ---------------------------------------------------------------- README, from the report


def _report_compare() -> dict[str, dict[str, str]]:
    header, rows = table(REPORT, "estimator | status (noisy) | rms_error [m]")
    return {re.match(r"`([^`]+)`", r[0])[1]: dict(zip(header, r, strict=True)) for r in rows}


def test_readme_compare_table_is_the_reports():
    """The README's closed-loop comparison (10 estimators × 5 seeds × 300 s, and noise-free) is
    the report's section "Velocity estimators compared", printed as the report prints it."""
    report = _report_compare()
    header, rows = table(README, "estimator | status (noisy) | rms_error [m]")
    same = {
        "status (noisy)": "status (noisy)",
        "rms_error [m]": "rms_error [m]",
        "rms_error_steady [m]": "rms_error_steady [m]",
        "rms_velocity_error [m/s]": "rms_velocity_error [m/s]",
        "control_variation [N/s]": "control_variation [N/s]",
        "rms_error noise-free": "noise-free: rms_error [m]",
    }
    assert set(header[1:]) == set(same), header
    assert len(rows) == 10
    for row in rows:
        label = re.match(r"`([^`]+)`", row[0])[1]
        theirs = report[label]
        for column, cell in zip(header[1:], row[1:], strict=True):
            what = f"{label}: {column}"
            if column == "rms_error noise-free" and "diverged" in cell:
                assert cell == theirs["noise-free: status"], what
                continue
            mine, reported = numbers(cell.partition(" (")[0]), numbers(theirs[same[column]])
            if not mine:  # "ok", "—"
                assert cell == theirs[same[column]], what
                continue
            assert mine == reported[: len(mine)], f"{what}: {cell} here, {theirs[same[column]]}"


SWEEP_COMMAND = (
    "frictionlab sweep configs/paper-noisy.yaml -g estimator.k=1,3,10,30,100,300 \\\n"
    "  -g estimator.gamma=0.5,10,100,1000,3000,10000 simulation.duration=3000"
)


def _kg_table(text: str, before: str) -> dict[tuple[str, str], str]:
    header, rows = table(text, "k \\ γ", before)
    return {(r[0], g): c for r in rows for g, c in zip(header[1:], r[1:], strict=True)}


def test_readme_noise_free_maps_agree_with_the_report():
    """The README's noise-free 6 × 6 map over 300 s / 3000 s is the report's at the same points
    (the report prints 3 digits, the README up to 4: both roundings of one value)."""
    assert SWEEP_COMMAND in README
    mine = _kg_table(README, "noise-free — 300 s / 3000 s")
    theirs = _kg_table(REPORT, "noise-free — 300 s / 3000 s")
    assert len(mine) == 36
    for (k, gamma), cell in mine.items():
        a, b = numbers(cell), numbers(theirs[(k, gamma)])
        assert ("div." in cell) == ("div." in theirs[(k, gamma)]), (k, gamma, cell)
        if len(a) == 1:  # one time: both runs diverged at the same instant
            assert len(b) == 2, (k, gamma, cell)
            a = a * 2
        for x, y in zip(a, b, strict=True):
            agree(x, y, f"k = {k}, γ = {gamma}")


def test_readme_noisy_map_prose_follows_its_table():
    """'diverge between 1225 s and 1724 s', '1540 s of a 3000 s run' are the table's cells."""
    cells_ = _kg_table(README, "noise std 0.01 m — 300 s / 3000 s")
    long = [
        float(numbers(c)[1]) for c in cells_.values() if " / div. " in c and "div. " not in c[:5]
    ]
    assert f"between {min(long):g} s and {max(long):g} s" in README
    assert f"diverge at {numbers(cells_[('100', '1000')])[1]} s of a 3000 s run" in README


# ---------------------------------------------------------------- README, short runs here


def _simulate(preset: str, *overrides: str):
    from frictionlab.loop.simulate import simulate
    from frictionlab.store.scenarios import load_scenario

    return simulate(load_scenario(ROOT / "configs" / f"{preset}.yaml", list(overrides)))


def test_readme_filter_gains_table_is_measured():
    """The README's table of larger filter gains: seven 300 s runs of the paper's example."""
    header, rows = table(README, "k | γ | noise std | status")
    columns = {name.split(" ")[0]: i for i, name in enumerate(header)}
    assert len(rows) == 7
    for row in rows:
        k, gamma, std = row[0], row[1], row[2]
        run = _simulate(
            "paper-noisy" if float(std) else "paper",
            f"estimator.k={k}",
            f"estimator.gamma={gamma}",
        )
        what = f"k = {k}, γ = {gamma}, noise {std}"
        status = row[columns["status"]]
        if status.startswith("diverged"):
            assert run.status == "diverged", what
            printed(numbers(status)[0], run.diverged_at, what)
            continue
        assert run.status == status == "ok", what
        for metric in ("rms_error", "rms_error_steady", "rms_velocity_error", "control_variation"):
            printed(row[columns[metric]], run.metrics[metric], f"{what}: {metric}")


# ---------------------------------------------------------------- docs/estimators.md, short runs


OPEN_LOOP_ROWS = {  # the table's rows → the variants that make them
    "finite-difference": "finite-difference",
    "dirty-derivative (τ = 10 ms)": "dirty-derivative:tau=0.01",
    "levant (L = 1)": "levant:lipschitz=1",
    "levant, order 2 (L = 1)": "levant:lipschitz=1,order=2",
    "high-gain (ε = 10 ms)": "high-gain:epsilon=0.01",
    "kalman (q = 1, r = 1e-4)": "kalman:process_noise=1,measurement_noise=1e-4",
    "adaptive (paper: k = 1, γ = 0.5)": "adaptive:k=1,gamma=0.5",
    "adaptive (k = 100, γ = 2000)": "adaptive:k=100,gamma=2000",
}


def _sine_fit(t: np.ndarray, x: np.ndarray, omega: float) -> complex:
    """The least-squares a cos ωt + b sin ωt (+ c) of x, as the phasor a − i b."""
    design = np.c_[np.cos(omega * t), np.sin(omega * t), np.ones_like(t)]
    a, b, _ = np.linalg.lstsq(design, x, rcond=None)[0]
    return complex(a, -b)


def test_estimators_open_loop_table_is_measured(tmp_path):
    """docs/estimators.md, "Measured figures": y = 0.02 sin(π t) at Ts = 1 ms, 20 s, over
    t ∈ [10, 20] s; lag and gain of the fitted sine against y', and the RMS error, noise-free and
    with σ = 0.01 m (seed 1)."""
    from frictionlab.openloop.estimate import estimate
    from frictionlab.store.sources import load_source

    _, rows = table(ESTIMATORS_PAGE, "estimator | lag [ms] | gain")
    assert [r[0] for r in rows] == list(OPEN_LOOP_ROWS)
    omega, found = math.pi, {}
    for std in (0.0, 0.01):
        spec = tmp_path / f"sine-{std}.yaml"
        spec.write_text(
            "kind: sine\namplitude: 0.02\nfrequency: 0.5\nsample_time: 0.001\nduration: 20.0\n"
            f"noise: {{std: {std}, seed: 1}}\n",
            encoding="utf-8",
        )
        source = load_source(spec)
        done = estimate(source, list(OPEN_LOOP_ROWS.values()), skip=10.0)
        window = source.time >= 10.0 - 1e-9
        t, truth = (
            source.time[window],
            _sine_fit(source.time[window], source.velocity[window], omega),
        )
        for row, e in zip(OPEN_LOOP_ROWS, done.estimates, strict=True):
            fit = _sine_fit(t, e.vhat[window], omega) / truth
            found[row, std] = (-np.angle(fit) / omega * 1e3, abs(fit), e.metrics["rms_error"], e)
    for row in rows:
        lag, gain, rms, _ = found[row[0], 0.0]
        printed(row[1], lag, f"{row[0]}: lag [ms]")
        printed(row[2], gain, f"{row[0]}: gain")
        printed(row[3], rms, f"{row[0]}: RMS error")
        printed(row[4], found[row[0], 0.01][2], f"{row[0]}: RMS error, σ = 0.01 m")
    # the best-fit lag `frictionlab estimate` reports, a different measure, named beside the table
    paper = found["adaptive (paper: k = 1, γ = 0.5)", 0.0][3]
    phrase = re.search(r"best-fit lag of `frictionlab estimate`.*?(\d+) ms", ESTIMATORS_PAGE, re.S)
    assert phrase, "the sentence on the best-fit lag"
    printed(phrase[1], paper.metrics["lag"] * 1e3, "the paper filter's best-fit lag [ms]")


CLOSED_LOOP_ROWS = {  # the table's rows → the estimator section they run with
    "finite-difference": "{kind: finite-difference}",
    "dirty-derivative": "{kind: dirty-derivative}",
    "levant": "{kind: levant}",
    "levant, order 2": "{kind: levant, order: 2}",
    "high-gain": "{kind: high-gain}",
    "kalman": "{kind: kalman}",
    "adaptive (paper gains)": "{kind: adaptive}",
    "adaptive, k = 100, γ = 2000": "{kind: adaptive, k: 100, gamma: 2000}",
    "… with leakage = 1": "{kind: adaptive, k: 100, gamma: 2000, leakage: 1}",
    "… with deadzone = 0.04": "{kind: adaptive, k: 100, gamma: 2000, deadzone: 0.04}",
}


def test_estimators_closed_loop_table_is_measured():
    """docs/estimators.md's closed-loop table: the paper's example, 300 s, each estimator at its
    defaults, noise-free and noisy (20 runs; the diverged ones stop early)."""
    _, rows = table(ESTIMATORS_PAGE, "estimator | noise-free | σ = 0.01 m")
    assert [r[0] for r in rows] == list(CLOSED_LOOP_ROWS)
    for row in rows:
        for preset, cell in (("paper", row[1]), ("paper-noisy", row[2])):
            run = _simulate(preset, f"estimator={CLOSED_LOOP_ROWS[row[0]]}")
            what = f"{row[0]}, {preset}"
            shown = numbers(cell.partition(" (")[0])
            if cell.startswith("diverged"):
                assert run.status == "diverged", what
                printed(shown[0], run.diverged_at, what)
                continue
            assert cell.startswith("ok: ") and run.status == "ok", what
            for text, metric in zip(
                shown, ("rms_error", "rms_velocity_error", "control_variation"), strict=True
            ):
                printed(text, run.metrics[metric], f"{what}: {metric}")
        if row[0] == "levant":  # the README's comparison notes its chattering, noise-free
            chatter = re.search(r"`levant:lipschitz=1` \|.*\(chatters: (\S+) N/s\)", README)
            assert chatter, "the README's levant row"
            run = _simulate("paper", f"estimator={CLOSED_LOOP_ROWS['levant']}")
            printed(chatter[1], run.metrics["control_variation"], "levant noise-free chattering")
    full = golden("run-full-state")["metrics"]
    phrase = re.search(
        r"The full-state law \(true velocity\) gives (\S+), 0, (\S+)\.", ESTIMATORS_PAGE
    )
    assert phrase, "the full-state sentence"
    printed(phrase[1], full["rms_error"], "full state rms_error")
    printed(phrase[2], full["control_variation"], "full state control_variation")


# ---------------------------------------------------------------- docs/ci.md


CI_PAGE = (ROOT / "docs" / "ci.md").read_text(encoding="utf-8")


def test_ci_file_sizes_are_measured(tmp_path):
    """'the presets' 300 s runs at `every: 10` are A–B MB': the results files of the presets
    that run 300 s without diverging, as `frictionlab run` writes them."""
    from frictionlab.store.scenarios import load_scenario
    from frictionlab.studies.experiment import run_to_file

    phrase = re.search(r"that run 300 s without\s+diverging\) are (\S+)–(\S+) MB", CI_PAGE)
    assert phrase, "the file sizes' sentence"
    sizes = []
    for preset in ("full-state", "no-compensation", "compare-noisy"):
        scenario = load_scenario(ROOT / "configs" / f"{preset}.yaml")
        assert scenario.simulation.duration == 300 and scenario.output.every == 10, preset
        run = run_to_file(scenario, tmp_path / f"{preset}.h5")
        assert run.status == "ok", preset
        sizes.append((tmp_path / f"{preset}.h5").stat().st_size / 1e6)
    printed(phrase[1], min(sizes), "the smallest file [MB]")
    printed(phrase[2], max(sizes), "the largest file [MB]")


def test_ci_mass_change_moves_the_full_state_metrics():
    """'the plant's mass changed by 1e-6 (relative) moves the full-state preset's rms_error by A
    and its control_variation by B, relative'."""
    phrase = re.search(
        r"mass changed by 1e-6 \(relative\) moves the full-state preset's\s+`rms_error` by (\S+) "
        r"and its `control_variation` by (\S+), relative",
        CI_PAGE,
    )
    assert phrase, "the mass-change sentence"
    before = golden("run-full-state")["metrics"]
    after = _simulate("full-state", "plant.mass=10.00001").metrics
    for text, metric in zip(phrase.groups(), ("rms_error", "control_variation"), strict=True):
        printed(text, abs(after[metric] / before[metric] - 1), f"mass + 1e-6: {metric}")


# ---------------------------------------------------------------- docs/plot.md, from the report


def test_plot_page_counts_the_reports_runs():
    """docs/plot.md's 'N runs in M sweeps, C in the comparison' are the report's: its last
    section's count, and its comparison's rows × (seeds + noise-free)."""
    page = (ROOT / "docs" / "plot.md").read_text(encoding="utf-8")
    phrase = re.search(r"— (\d+) runs in (\d+) sweeps, (\d+) in the comparison", page)
    assert phrase, "plot.md's count of the report's runs"
    runs, sweeps, compared = (int(x) for x in phrase.groups())
    assert f"{runs} runs in {sweeps} sweeps" in REPORT
    seeds = int(re.search(r"over the seeds 1…(\d+)", REPORT)[1])
    assert compared == len(_report_compare()) * (seeds + 1)


def test_readme_maps_early_divergences_are_measured():
    """The cells of the README's two 6 × 6 maps where both runs diverge within 30 s: cheap to
    run again (a run stops at its divergence; up to it the 300 s and 3000 s runs are one run)."""
    checked = 0
    for before, preset in (
        ("noise-free — 300 s / 3000 s", "paper"),
        ("noise std 0.01 m — 300 s / 3000 s", "paper-noisy"),
    ):
        for (k, gamma), cell in _kg_table(README, before).items():
            shown = numbers(cell)
            if not (cell.startswith("div.") and len(shown) == 1 and float(shown[0]) < 30):
                continue
            run = _simulate(preset, f"estimator.k={k}", f"estimator.gamma={gamma}")
            assert run.status == "diverged", (preset, k, gamma)
            printed(shown[0], run.diverged_at, f"{preset}, k = {k}, γ = {gamma}")
            checked += 1
    assert checked >= 30


def test_readme_finite_difference_under_noise_stops_where_it_says():
    """'finite-difference, noise 4 mm, seed 1: stopped at 0.274 s' (the fuzzy basis' 0/0)."""
    phrase = re.search(r"finite-difference, noise\s+4 mm, seed 1: stopped at (\S+) s", README)
    assert phrase, "the README's log-sum-exp sentence"
    run = _simulate("paper-noisy", "estimator={kind: finite-difference}", "noise.std=0.004")
    assert run.status == "diverged"
    printed(phrase[1], run.diverged_at, "finite-difference, noise 4 mm")


def test_readme_map_prose_follows_its_tables():
    """The README's sentences on its noise-free map: ranges of its cells, the full-state loop's
    error over 300 s (golden) and over 3000 s (the report)."""
    cells_ = _kg_table(README, "noise-free — 300 s / 3000 s")
    column = [numbers(c) for (_, g), c in cells_.items() if g == "1000"]
    late = [float(numbers(c)[1]) for (k, g), c in cells_.items() if g == "100" and float(k) <= 30]
    phrase = re.search(r"diverges at (\S+)–(\S+) s; γ = 1000", README)
    printed(phrase[1], min(late), "γ = 100 noise-free: first divergence")
    printed(phrase[2], max(late), "γ = 100 noise-free: last divergence")
    short, long = zip(*((float(a), float(b)) for a, b in column), strict=True)
    phrase = re.search(r"grows from (\S+)–(\S+) m over 300 s to (\S+)–(\S+) m over 3000 s", README)
    for text, value in zip(
        phrase.groups(), (min(short), max(short), min(long), max(long)), strict=True
    ):
        printed(text, value, "γ = 1000 noise-free: steady error")
    phrase = re.search(
        r"full-state\s+loop's (\S+) m over the same window \((\S+) m over 300 s\)", README
    )
    assert phrase, "the README's full-state comparison"
    reported = re.search(r"The full-state loop has (\S+) m over that window", REPORT)
    agree(phrase[1], reported[1], "the full-state loop over [100, 3000] s")
    printed(phrase[2], golden("run-full-state")["metrics"]["rms_error_steady"], "full state, 300 s")


def test_estimators_switching_gain_under_noise():
    """docs/estimators.md on the adaptive filter under noise: the growth rate of ε̂_T, what
    leakage = 1/s bounds it to, and how much a dead zone of 4σ slows it (open loop, 60 s)."""
    from test_estimators import open_loop, ramp_and_sine

    phrase = re.search(
        r"\((\S+) m/s per s at σ = 0.01\)\.\s+On that ramp and sine with σ = 0.01 m \(seed 2\) over "
        r"60 s, leakage = 1/s keeps it bounded\s+\((\S+)–(\S+) m/s after the first 10 s, below "
        r"max\|e_T\|/leakage = (\S+) m/s\); a dead zone of 4σ\s+slows its growth over the second "
        r"half (\S+)-fold",
        ESTIMATORS_PAGE,
    )
    assert phrase, "the sentences on ε̂_T under noise"
    ts, sigma = 1e-3, 0.01
    _, y, _ = ramp_and_sine(ts, 60.0)
    y = y + np.random.default_rng(2).normal(0.0, sigma, y.size)
    half, settled = int(30 / ts), int(10 / ts)
    (_, plain), (_, leaky), (_, dead) = (
        open_loop({"kind": "adaptive", **extra}, y, ts)
        for extra in ({}, {"leakage": 1.0}, {"deadzone": 4 * sigma})
    )
    printed(phrase[1], sigma * math.sqrt(2 / math.pi), "σ √(2/π)")
    assert (plain[-1, 1] - plain[half, 1]) / 30 == pytest.approx(
        sigma * math.sqrt(2 / math.pi), rel=0.05
    )
    printed(phrase[2], leaky[settled:, 1].min(), "leaky ε̂_T, lowest")
    printed(phrase[3], leaky[settled:, 1].max(), "leaky ε̂_T, highest")
    printed(phrase[4], np.abs(leaky[:, 2]).max() / 1.0, "max|e_T| / leakage")
    growth = [x[-1, 1] - x[half, 1] for x in (plain, dead)]
    printed(phrase[5], growth[0] / growth[1], "the dead zone's slowing")


# ---------------------------------------------------------------- docs/model.md §6, short runs


def test_model_page_published_gains_divergence():
    """docs/model.md §6: the published gains diverge at the same time at finer sample times, and
    the recorded signals show v̂ far below v and the weights driven negative before it."""
    page = (ROOT / "docs" / "model.md").read_text(encoding="utf-8")
    phrase = re.search(
        r"at Ts = 0\.1 ms and 0\.01 ms the\s+same run diverges at (\S+) s and (\S+) s", page
    )
    assert phrase, "model.md's sample-time sentence"
    for text, ts in zip(phrase.groups(), ("0.0001", "0.00001"), strict=True):
        run = _simulate("paper", f"simulation.sample_time={ts}")
        assert run.status == "diverged", ts
        printed(text, run.diverged_at, f"published gains at Ts = {ts} s")
    phrase = re.search(
        r"v̂ stays far below v \((\S+) m/s against (\S+) m/s at\s+t = 2\.2 s\), the weights k̂ are "
        r"driven negative \(down to −(\S+) 1/m at 2\.2 s",
        page,
    )
    assert phrase, "model.md's account of the divergence"
    signals = _simulate("paper", "output.every=1").signals
    at = int(np.searchsorted(signals["time"], 2.2 - 1e-9))
    printed(phrase[1], signals["velocity_estimate"][at], "v̂ at 2.2 s")
    printed(phrase[2], signals["velocity"][at], "v at 2.2 s")
    printed(phrase[3], -signals["weights"][: at + 1].min(), "lowest weight up to 2.2 s")
