"""`sweep --perturb REL` and frictionlab.studies.conditioning: roundoff-level copies of each point,
bit-identity of the point itself, and the fragile flag on a small case."""

import math

import pandas as pd
import pytest
from conftest import CONFIGS, invoke

from frictionlab.loop.simulate import simulate
from frictionlab.store.scenarios import load_scenario
from frictionlab.studies.conditioning import Conditioning, conditioning, relative_spread
from frictionlab.studies.sweep import parse_grid
from frictionlab.studies.sweep import run_sweep as sweep
from frictionlab.studies.sweep.grid import PERTURB
from frictionlab.studies.sweep.load import Sweep, SweepAxis
from frictionlab.studies.sweep.plan import build

SHORT = ["simulation.duration=5", "metrics.steady_after=1"]


def test_copies_multiply_the_real_valued_grid_values_only(tmp_path):
    """Each point three times: as it is and × (1 ± REL) for the real-valued axes (γ), not for a
    count (substeps); the point itself is the unperturbed sweep's run bit for bit."""
    base = load_scenario(CONFIGS / "paper.yaml", SHORT)
    grids = ["estimator.gamma=1000,3000", "simulation.substeps=1,2"]
    plan = build(base, [parse_grid(g) for g in grids], perturb=1e-9)
    assert len(plan.rows) == 2 * 2 * 3
    assert plan.axes[-1].path == PERTURB and plan.axes[-1].perturbs == ("estimator.gamma",)
    seen = {}
    for row in plan.rows:
        sc = plan.scenario(row)
        values = plan.values(row.point)
        seen[(values["estimator.gamma"], values["simulation.substeps"], values[PERTURB])] = sc
    for (gamma, substeps, rel), sc in seen.items():
        assert sc.estimator.gamma == gamma * (1.0 + rel)
        assert sc.simulation.substeps == substeps
    perturbed = sweep(base, grids[:1], out=tmp_path / "p.h5", workers=1, perturb=1e-9)
    plain = sweep(base, grids[:1], out=tmp_path / "q.h5", workers=1)
    zero = perturbed.table[perturbed.table[PERTURB] == 0.0].reset_index(drop=True)
    for m in ("rms_error", "rms_error_steady", "control_variation"):
        assert list(zero[m]) == list(plain.table.reset_index(drop=True)[m])
    row = perturbed.table.index[perturbed.table[PERTURB] == 1e-9][0]
    assert perturbed.point_scenario(row).estimator.gamma == 1000 * (1 + 1e-9)


def test_perturb_resumes_and_bad_input_is_one_line(tmp_path):
    out = tmp_path / "s.h5"
    args = ["sweep", CONFIGS / "paper.yaml", *[f"--set={s}" for s in SHORT], "--out", out]
    first = invoke(*args, "--grid", "estimator.gamma=1000", "--perturb", "1e-12", "--quiet")
    assert first.exit_code == 0, first.stderr
    again = invoke(*args, "--grid", "estimator.gamma=1000", "--perturb", "1e-12")
    assert again.exit_code == 0 and "3 of 3 runs done" in again.stderr + again.stdout
    assert "fragile under --perturb: " in again.stdout
    for extra, message in [
        (["--grid", "estimator.gamma=1000", "--perturb", "0"], "--perturb 0: REL must be > 0"),
        (["--grid", "simulation.substeps=1,2", "--perturb", "1e-12"], "no grid of real-valued"),
        (
            [
                "--grid",
                "estimator.gamma=1,2",
                "--grid",
                "estimator.k=1,2",
                "--zip",
                "--perturb",
                "1e-9",
            ],
            "--perturb does not combine with --zip",
        ),
    ]:
        result = invoke(*args, "--force", *extra)
        lines = result.stderr.strip().splitlines()
        assert result.exit_code == 2 and len(lines) == 1 and message in lines[0], lines


def fake(rows: list[dict]) -> Sweep:
    """A perturbed sweep's aggregates, made by hand: the rule applied to known numbers."""
    agg = pd.DataFrame(rows)
    axes = [
        SweepAxis("estimator.gamma", (1.0,), "list"),
        SweepAxis(PERTURB, (0.0, 1e-12, -1e-12), "list"),
    ]
    return Sweep(None, {}, axes, False, 1, None, agg)  # type: ignore[arg-type]


def point(gamma, rel, mean, diverged=0, at=math.nan, runs=1):
    return {
        "estimator.gamma": gamma,
        PERTURB: rel,
        "runs": runs,
        "diverged": diverged,
        "diverged_at.mean": at,
        "rms_error_steady.mean": mean,
    }


def test_fragile_flag_on_a_small_case():
    """γ = 1: the copies print the same 3 digits (0.0585 … 0.05854): not fragile, spread 1e-4.
    γ = 2: one copy prints 0.0601: fragile, spread (0.0601 − 0.0585)/0.0585. γ = 3: one copy
    diverges: fragile whatever the digits."""
    rows = [
        point(1.0, 0.0, 0.05850), point(1.0, 1e-12, 0.058506), point(1.0, -1e-12, 0.058504),
        point(2.0, 0.0, 0.05850), point(2.0, 1e-12, 0.0601), point(2.0, -1e-12, 0.0585),
        point(3.0, 0.0, 0.05850), point(3.0, 1e-12, math.nan, 1, 2.37), point(3.0, -1e-12, 0.0585),
    ]  # fmt: skip
    found = {c.values["estimator.gamma"]: c for c in conditioning(fake(rows), "rms_error_steady")}
    assert not found[1.0].fragile and found[1.0].spread == pytest.approx(6e-6 / 0.0585)
    assert found[2.0].fragile and found[2.0].copies == ("0.0601", "0.0585")
    assert found[2.0].spread == pytest.approx((0.0601 - 0.0585) / 0.0585)
    assert found[3.0].fragile and found[3.0].copies[0] == "1/1 diverged at 2.37 s"
    assert relative_spread([0.0, 1.0]) != relative_spread([0.0, 1.0])  # NaN: no scale
    assert Conditioning({}, "a", ("a", "a"), 0.0).fragile is False


def test_a_chaotic_cell_is_flagged_and_a_regular_one_is_not(tmp_path):
    """The paper's example over 300 s, noise-free: with k = 1, γ = 100 a relative change of 1e-12
    in the gains moves rms_error_steady in its second digit; with k = 3 it does not move at all."""
    base = load_scenario(CONFIGS / "paper.yaml")
    grids = ["estimator.k=1,3", "estimator.gamma=100"]
    result = sweep(base, grids, out=tmp_path / "c.h5", workers=1, perturb=1e-12)
    found = {c.values["estimator.k"]: c for c in conditioning(result, "rms_error_steady")}
    assert found[1.0].fragile and found[1.0].spread > 0.01
    assert not found[3.0].fragile and found[3.0].spread < 1e-9
    one = simulate(load_scenario(CONFIGS / "paper.yaml", ["estimator.k=1", "estimator.gamma=100"]))
    assert found[1.0].printed == f"{one.metrics['rms_error_steady']:.3g}"
