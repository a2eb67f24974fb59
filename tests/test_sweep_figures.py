"""Sweep maps (`frictionlab plot SWEEP.h5`): the colour of a cell is the mean over the seeds that
did not diverge, diverged points are marked with their divergence time, log grids get log axes,
seeds give a spread panel, one axis gives a line plot, other axes small multiples, and bad input is
one line with exit 2. On real small sweeps of the paper's example (2 s horizons)."""

import math

import numpy as np
import pytest
from matplotlib.collections import QuadMesh
from matplotlib.patches import Rectangle

from frictionlab.base.errors import UserError
from frictionlab.figures.maps import seconds, value
from frictionlab.figures.panels import DIVERGENCE
from frictionlab.figures.sweep_data import cells, log_axis, select
from frictionlab.figures.sweeps import sweep_figure
from frictionlab.loop.simulate import simulate
from frictionlab.store.results import save_run
from frictionlab.studies.sweep import run_sweep
from frictionlab.studies.sweep.load import SweepAxis
from tests.conftest import invoke, one_error_line, scenario

SHORT = ("simulation.duration=2", "metrics.steady_after=0")
# k × γ at 2 s: γ = 10000 with k = 1 diverges (0.76 s noise-free), k = 1, γ = 0.5 runs 2 s
GRIDS = ["estimator.k=log:1:300:3", "estimator.gamma=log:0.5:10000:3"]


@pytest.fixture(scope="module")
def clean(tmp_path_factory):
    path = tmp_path_factory.mktemp("sweeps") / "kg.h5"
    return run_sweep(scenario("paper", *SHORT), GRIDS, out=path, workers=1)


@pytest.fixture(scope="module")
def noisy(tmp_path_factory):
    path = tmp_path_factory.mktemp("sweeps") / "kg-noisy.h5"
    return run_sweep(scenario("paper-noisy", *SHORT), GRIDS, seeds=3, out=path, workers=1)


@pytest.fixture(scope="module")
def three(tmp_path_factory):
    """Three axes: k × γ × noise.std (a list), 2 × 2 × 2 points."""
    path = tmp_path_factory.mktemp("sweeps") / "three.h5"
    grids = ["estimator.k=10,100", "estimator.gamma=300,10000", "noise.std=0,0.01"]
    return run_sweep(scenario("paper", *SHORT), grids, out=path, workers=1)


def maps(fig):
    return [ax for ax in fig.axes if (ax.get_gid() or "").startswith("map-")]


def marks(ax, kind=Rectangle):
    return [a for a in ax.get_children() if a.get_gid() == DIVERGENCE and isinstance(a, kind)]


# ------------------------------------------------------------------ the heat map


def test_heat_map_colour_is_the_mean_over_surviving_seeds(noisy):
    fig = sweep_figure([noisy], "estimator.gamma", "estimator.k", "rms_error")
    mean_ax, std_ax = maps(fig)  # seeds: a second panel with the spread
    mesh = next(c for c in mean_ax.collections if isinstance(c, QuadMesh))
    drawn = np.ma.filled(mesh.get_array(), np.nan).reshape(3, 3)  # rows k, columns γ (sorted)
    t = noisy.table
    for i, k in enumerate(sorted(set(t["estimator.k"]))):
        for j, g in enumerate(sorted(set(t["estimator.gamma"]))):
            runs = t[(t["estimator.k"] == k) & (t["estimator.gamma"] == g)]
            ok = runs[runs["status"] != "diverged"]["rms_error"]
            expected = ok.mean() if len(ok) else math.nan
            assert np.isclose(drawn[i, j], expected, equal_nan=True), (k, g)
    std_mesh = next(c for c in std_ax.collections if isinstance(c, QuadMesh))
    stds = np.ma.filled(std_mesh.get_array(), np.nan)
    assert np.nanmax(stds) > 0  # three seeds of noise: a spread


def test_diverged_points_are_marked_with_their_time(clean):
    agg = clean.aggregates
    diverged = agg[agg["diverged"] == agg["runs"]]
    assert 0 < len(diverged) < len(agg)  # the grid holds both
    fig = sweep_figure([clean], "estimator.gamma", "estimator.k")
    (ax,) = maps(fig)
    assert len(marks(ax)) == len(diverged)
    texts = [t.get_text() for t in ax.texts]
    for at in diverged["diverged_at.mean"]:
        assert f"div.\n{seconds(at)}" in texts
    # a diverged cell has no colour: its metrics cover only the samples before the blow-up
    mesh = next(c for c in ax.collections if isinstance(c, QuadMesh))
    assert np.ma.count_masked(mesh.get_array()) >= len(diverged)


def test_log_grids_get_log_axes_and_lists_that_span_decades_say_so(clean, three):
    fig = sweep_figure([clean], "estimator.gamma", "estimator.k")
    (ax,) = maps(fig)
    assert ax.get_xscale() == "log" and ax.get_yscale() == "log"
    assert [t.get_text() for t in ax.get_xticklabels()] == ["0.5", "70.7", "10000"]
    listed = SweepAxis("estimator.gamma", (0.5, 10, 100, 1000), "list")
    assert log_axis(listed) == (True, "log scale")
    assert log_axis(SweepAxis("estimator.k", (10, 30, 50), "list"))[0] is False
    assert log_axis(SweepAxis("estimator.k", (1.0, 500.0, 1000.0), "lin"))[0] is False
    fig = sweep_figure([three], "estimator.gamma", "estimator.k", "rms_error")
    assert all(ax.get_xscale() == "linear" for ax in maps(fig))  # 300, 10000: two values


def test_every_axis_says_its_unit(noisy):
    fig = sweep_figure([noisy], "estimator.gamma", "estimator.k", "rms_error")
    for ax in maps(fig):
        assert ax.get_xlabel() == "gamma [1/s²]" and ax.get_ylabel() == "k [1/s]"
    bars = [ax.get_ylabel() for ax in fig.axes if ax not in maps(fig) and ax.get_ylabel()]
    assert bars and all(b.startswith("rms_error [m]") for b in bars)
    fig = sweep_figure([noisy], "estimator.k", None, "rms_error", ["estimator.gamma=0.5"])
    (line,) = [ax for ax in fig.axes if ax.get_gid() == "line"]
    assert line.get_xlabel() == "k [1/s]" and line.get_ylabel().startswith("rms_error [m]")


def test_partly_diverged_point_keeps_the_mean_of_the_others(noisy):
    agg = noisy.aggregates
    some = agg[(agg["diverged"] > 0) & (agg["diverged"] < agg["runs"])]
    fig = sweep_figure([noisy], "estimator.gamma", "estimator.k", "rms_error")
    mean_ax = maps(fig)[0]
    dashed = [r for r in marks(mean_ax) if r.get_facecolor()[3] == 0]  # edges only
    assert len(dashed) == len(some)
    for _, p in some.iterrows():
        assert f"{value(p['rms_error.mean'])}\n{p['diverged']}/{p['runs']} div." in [
            t.get_text() for t in mean_ax.texts
        ]


def test_other_axes_give_small_multiples_or_a_slice(three):
    sel = select(three, "estimator.gamma", "estimator.k", "rms_error")
    assert [s for s in sel.slices] == [{"noise.std": 0.0}, {"noise.std": 0.01}]
    fig = sweep_figure([three], "estimator.gamma", "estimator.k", "rms_error")
    titles = [ax.get_title(loc="left") for ax in maps(fig)]
    assert sorted(t.rsplit("· ", 1)[1] for t in titles) == ["std = 0", "std = 0.01"]
    one = select(three, "estimator.gamma", "estimator.k", "rms_error", ["noise.std=0.01"])
    assert one.slices == [{}] and one.fixed == {"noise.std": 0.01}
    c = cells(three, one, {})
    t = three.table
    row = t[(t["noise.std"] == 0.01) & (t["estimator.k"] == 10) & (t["estimator.gamma"] == 300)]
    assert c.mean[0, 0] == pytest.approx(float(row["rms_error"].iloc[0]))


# ------------------------------------------------------------------ the line plot


def test_one_axis_is_a_line_plot_of_mean_and_std(noisy):
    sel = select(noisy, "estimator.k", None, "rms_error", ["estimator.gamma=70.7106781187"])
    assert sel.y is None
    c = cells(noisy, sel, {})
    t = noisy.table
    g = t[np.isclose(t["estimator.gamma"], 70.7106781187)]
    for j, k in enumerate(sorted(set(g["estimator.k"]))):
        ok = g[(g["estimator.k"] == k) & (g["status"] != "diverged")]["rms_error"]
        assert c.mean[0, j] == pytest.approx(ok.mean())
        assert c.std[0, j] == pytest.approx(ok.std(ddof=1))
    fig = sweep_figure([noisy], "estimator.k", None, "rms_error", ["estimator.gamma=70.7106781187"])
    ax = fig.axes[0]
    line = ax.get_lines()[0]
    assert np.allclose(line.get_ydata(), c.mean[0])
    assert ax.get_xscale() == "log"


def test_line_plot_marks_diverged_points(clean):
    fig = sweep_figure([clean], "estimator.gamma", None, "rms_error", ["estimator.k=1"])
    ax = fig.axes[0]
    crosses = [a for a in ax.get_lines() if a.get_gid() == DIVERGENCE]
    agg = clean.aggregates
    k1 = agg[(agg["estimator.k"] == 1) & (agg["diverged"] == agg["runs"])]
    assert len(crosses) == len(k1) > 0
    assert {t.get_text() for t in ax.texts} >= {seconds(a) for a in k1["diverged_at.mean"]}


def test_x_alone_draws_a_line_per_value_of_the_other_axis(clean):
    fig = sweep_figure([clean], "estimator.gamma", metric="rms_error")
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert labels == ["k = 1 1/s", "k = 17.32 1/s", "k = 300 1/s"]


# ------------------------------------------------------------------ the command


@pytest.mark.slow
def test_plot_sweep_files_side_by_side(clean, noisy, tmp_path):
    result = invoke("plot", clean.path, noisy.path, "--out", tmp_path, "--metric", "rms_error")
    assert result.exit_code == 0, result.stderr
    out = tmp_path / "kg+kg-noisy-rms_error.png"
    assert result.stdout.strip() == f"saved {out}"
    data = out.read_bytes()
    assert data.startswith(b"\x89PNG") and len(data) > 20_000
    svg = invoke("plot", clean.path, "--x", "estimator.gamma", "--where", "estimator.k=1",
                 "--out", tmp_path, "--format", "svg", "--metric", "rms_error")  # fmt: skip
    assert svg.exit_code == 0, svg.stderr
    text = (tmp_path / "kg-rms_error-k1.svg").read_text()
    assert 'id="divergence' in text  # k = 1, γ = 10000 diverges


@pytest.mark.slow
def test_plot_sweep_bad_input_is_one_line(clean, tmp_path):
    run = simulate(scenario("paper", "simulation.duration=1"))
    run_file = tmp_path / "run.h5"
    save_run(run, run_file)
    cases = [
        ((clean.path, "--metric", "rms"), "--metric rms: not a metric of this sweep"),
        ((clean.path, "--x", "estimator.kk"), "--x estimator.kk: not an axis of this sweep"),
        ((clean.path, "--y", "estimator.k"), "--y needs --x"),
        ((clean.path, "--x", "estimator.k", "--y", "estimator.k"), "--y estimator.k: is --x"),
        ((clean.path, "--where", "estimator.k=7"), "not a value of estimator.k"),
        ((clean.path, "--where", "estimator.q=7"), "not an axis of this sweep"),
        ((clean.path, "--window", "0:1"), "--window: for run and estimate files"),
        ((clean.path, run_file), "sweep files are plotted with sweep files only"),
        ((run_file, "--metric", "rms_error"), "--metric: for sweep files"),
    ]
    for args, expected in cases:
        line = one_error_line(invoke("plot", *args, "--out", tmp_path))
        assert expected in line, (args, line)


def test_a_condition_applies_to_the_sweeps_that_have_its_axis(clean, noisy, tmp_path):
    """A map run with --perturb beside one without (the report's long maps): `perturb=0` draws
    the points themselves of the first and all of the second; an axis of neither is refused."""
    perturbed = run_sweep(
        scenario("paper", *SHORT),
        ["estimator.k=1,10", "estimator.gamma=10,1000"],
        perturb=1e-12,
        out=tmp_path / "p.h5",
        workers=1,
    )
    x, y = "estimator.gamma", "estimator.k"
    copies = sweep_figure([perturbed, noisy], x, y)
    alone = sweep_figure([perturbed, noisy], x, y, where=["perturb=0"])
    assert len(alone.axes) < len(copies.axes)  # one slice of the perturbed map, not three
    titles = [a.get_title() for a in alone.axes]
    assert not any("perturb = 1e-12" in t for t in titles), titles
    with pytest.raises(UserError, match="no_such"):
        sweep_figure([perturbed, noisy], x, y, where=["no_such=0"])
