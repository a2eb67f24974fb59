"""`sweep`: grids, the plan, bit-identity with `run`, seeds and aggregates, the sweep file, resuming,
load_sweep (pandas, xarray), the CLI's errors, Ctrl-C and a full disk. In this process
(`workers=1`); tests/test_sweep_processes.py starts the pools, Dask and the SIGKILLs."""

import json
import logging
import math

import h5py
import numpy as np
import pytest
from conftest import CONFIGS, invoke

from frictionlab.base.errors import UserError
from frictionlab.loop.simulate import simulate
from frictionlab.scenario.variants import parse_variant
from frictionlab.store.scenarios import load_scenario
from frictionlab.studies.sweep import load_sweep, parse_grid
from frictionlab.studies.sweep import run_sweep as sweep
from frictionlab.studies.sweep.plan import build

SHORT = ["simulation.duration=10", "metrics.steady_after=5"]
METRICS = ("rms_error", "rms_error_steady", "rms_velocity_error", "control_variation")


def test_value_lists_and_ranges():
    assert parse_grid("estimator.gamma=1,10,100").values == (1, 10, 100)
    assert parse_grid("estimator.gamma=log:1:1e4:5").values == (1, 10, 100, 1000, 10000)
    axis = parse_grid("estimator.k=lin:0:1:5")
    assert axis.values == (0, 0.25, 0.5, 0.75, 1) and axis.scale == "lin"
    third = parse_grid("estimator.k=lin:0:1:4").values[1]
    assert third == float(f"{1 / 3:.12g}")  # rounded to 12 digits, then exact in YAML
    assert parse_grid("estimator.gamma=log:10:1000:3").scale == "log"
    assert parse_grid("controller.fuzzy.centers=[-1, 1],[-1, 0, 1]").values == (
        [-1, 1],
        [-1, 0, 1],
    )


def test_estimator_variants_split_on_kinds():
    axis = parse_grid("estimator=kalman,levant:order=2,lipschitz=1,true,adaptive:gamma=1000")
    assert [v.label for v in axis.values] == [
        "kalman",
        "levant:lipschitz=1,order=2",
        "true",
        "adaptive:gamma=1000",
    ]


@pytest.mark.parametrize(
    "spec, message",
    [
        ("estimator.gamma", "--grid estimator.gamma: expected PATH=VALUES"),
        ("estimator.gamma=", "--grid estimator.gamma=: no values"),
        ("estimator.gamma=lin:1:2", "--grid estimator.gamma=lin:1:2: expected lin:START:STOP:NUM"),
        ("estimator.gamma=lin:1:2:0", "an empty range (NUM = 0"),
        ("estimator.gamma=log:0:2:3", "a log range needs START and STOP > 0"),
        ("estimator.gamma=lin:a:2:3", "START 'a' is not a number"),
        ("estimator.gamma=1,,2", "an empty value"),
        ("estimator.gamma=1,2,1", "the value 1 is given twice"),
        ("estimator..gamma=1", "is not a dotted path of keys"),
    ],
)
def test_malformed_grids_are_one_line_naming_the_grid(spec, message):
    with pytest.raises(UserError) as err:
        parse_grid(spec)
    assert message in str(err.value) and len(str(err.value).splitlines()) == 1
    assert str(err.value).startswith(f"--grid {spec}")


@pytest.mark.parametrize(
    "grids, message",
    [
        (
            ["estimator.gamma=-1,10"],
            "--grid estimator.gamma=-1,10 (value -1): estimator.gamma: must be > 0 (got -1)",
        ),
        (
            ["estimator.gama=1,10"],
            "--grid estimator.gama=1,10 (value 1): estimator.gama: unknown key (expected one of:",
        ),
        (
            ["estimator=kalman,nosuch"],
            "--grid estimator=kalman,nosuch (value nosuch): estimator.kind: unknown estimator",
        ),
        (["plant.mass=1", "plant.mass=2"], "--grid plant.mass=2: plant.mass has a grid already"),
        (
            ["estimator=kalman", "estimator.k=1"],
            "--grid estimator.k=1: estimator.k is inside estimator, which --grid estimator=kalman",
        ),
        (
            ["plant.mass=1,2", "noise.std=1,2,3"],
            "--zip pairs grids of equal length (plant.mass has 2, noise.std has 3 values)",
        ),
        (
            ["plant.friction.fc=1,1.2", "plant.friction.fs=1.1,3"],  # each fits, one pair not
            "--grid point plant.friction.fc=1.2, plant.friction.fs=1.1: plant.friction.fs: "
            "must be >= fc = 1.2 (got 1.1)",
        ),
    ],
)
def test_values_the_scenario_rejects_are_one_line_before_any_run(grids, message, tmp_path):
    sc = load_scenario(CONFIGS / "paper.yaml", SHORT)
    zip_ = "--zip" in message
    with pytest.raises(UserError) as err:
        sweep(sc, grids, zip_=zip_, out=tmp_path / "s.h5", workers=1)
    assert str(err.value).startswith(message), str(err.value)
    assert len(str(err.value).splitlines()) == 1
    assert not (tmp_path / "s.h5").exists()


def test_points_are_bit_identical_to_run_with_those_values_set(tmp_path):
    sc = load_scenario(CONFIGS / "paper.yaml", SHORT)
    result = sweep(
        sc,
        ["estimator.k=10,100", "estimator.gamma=log:100:1e4:3"],
        out=tmp_path / "s.h5",
        keep=tmp_path / "signals",
        workers=1,
    )
    assert result.complete and len(result.table) == 6
    assert list(result.table.columns[:3]) == ["estimator.k", "estimator.gamma", "seed"]
    for row, record in result.table.iterrows():
        k, gamma = record["estimator.k"], record["estimator.gamma"]
        direct = simulate(
            load_scenario(
                CONFIGS / "paper.yaml",
                [*SHORT, f"estimator.k={k:g}", f"estimator.gamma={gamma:g}"],
            )
        )
        assert record["status"] == direct.status
        for m, value in direct.metrics.items():  # bit for bit, NaN where NaN
            assert record[m] == value or (math.isnan(record[m]) and math.isnan(value)), m
        assert result.point_scenario(row) == direct.scenario
        from frictionlab.store.results import load_run

        saved = load_run(record["results"])
        assert np.array_equal(saved.signals["position"], direct.signals["position"])
    # the point's order: the first grid varies slowest
    assert list(result.table["estimator.k"]) == [10, 10, 10, 100, 100, 100]
    assert list(result.table["estimator.gamma"]) == [100, 1000, 10000] * 2


def test_zip_pairs_the_grids(tmp_path):
    sc = load_scenario(CONFIGS / "paper.yaml", ["simulation.duration=2"])
    result = sweep(
        sc, ["estimator.k=10,100", "estimator.gamma=1000,10000"], zip_=True,
        out=tmp_path / "s.h5", workers=1,
    )  # fmt: skip
    t = result.table
    assert list(zip(t["estimator.k"], t["estimator.gamma"])) == [(10, 1000), (100, 10000)]
    ds = result.to_xarray()
    assert ds["rms_error"].dims == ("point",)
    assert list(ds["estimator.gamma"].values) == [1000, 10000]


def test_seeds_noise_free_points_and_aggregates(tmp_path):
    sc = load_scenario(CONFIGS / "paper-noisy.yaml", SHORT)
    result = sweep(
        sc,
        ["noise.std=0,0.01", "estimator=adaptive:gamma=1000,k=100,adaptive"],
        seeds=3,
        out=tmp_path / "s.h5",
        workers=1,
    )
    t = result.table
    assert len(t) == 2 * 1 + 2 * 3  # a noise-free point runs once
    free = t[t["noise.std"] == 0]
    assert free["seed"].isna().all() and len(free) == 2
    noisy = t[(t["noise.std"] == 0.01) & (t["estimator"] == "adaptive:gamma=1000,k=100")]
    assert list(noisy["seed"]) == [1, 2, 3]
    assert len(set(noisy["rms_error"])) == 3  # other noise, other runs
    agg = result.aggregates
    tuned = agg[(agg["noise.std"] == 0.01) & (agg["estimator"] == "adaptive:gamma=1000,k=100")]
    for m in METRICS:
        assert tuned[f"{m}.mean"].item() == pytest.approx(np.mean(noisy[m]), rel=1e-12)
        assert tuned[f"{m}.std"].item() == pytest.approx(np.std(noisy[m], ddof=1), rel=1e-12)
    published = agg[(agg["noise.std"] == 0.01) & (agg["estimator"] == "adaptive")]
    assert published["diverged"].item() == 3 and published["status"].item() == "3/3 diverged"
    assert math.isnan(published["rms_error.mean"].item())  # diverged runs are left out
    times = t[(t["noise.std"] == 0.01) & (t["estimator"] == "adaptive")]["diverged_at"]
    assert published["diverged_at.mean"].item() == pytest.approx(times.mean())

    ds = result.to_xarray()
    assert ds["rms_error"].dims == ("noise.std", "estimator", "seed")
    assert list(ds["seed"].values) == [1, 2, 3]
    # a noise-free run is the run of every seed
    assert np.all(ds["rms_error"].sel({"noise.std": 0.0}).values[:, :1] ==
                  ds["rms_error"].sel({"noise.std": 0.0}).values)  # fmt: skip
    assert (
        ds["status"].sel({"noise.std": 0.01, "estimator": "adaptive"}).values.tolist()
        == ["diverged"] * 3
    )
    for row in noisy.index:
        assert result.point_scenario(row).noise.seed == noisy.loc[row, "seed"]


def test_seeds_on_a_noise_free_scenario_run_once_and_say_so(tmp_path):
    done = invoke("sweep", CONFIGS / "paper.yaml", "-g", "estimator.k=1,10", "--seeds", "3",
                  "simulation.duration=1", "--out", tmp_path / "s.h5")  # fmt: skip
    assert done.exit_code == 0, done.stderr
    assert "note: 2 of 2 points are noise-free (noise.std = 0) and run once; --seeds 3" in (
        done.stderr
    )
    assert load_sweep(tmp_path / "s.h5").rows_done == 2


def test_seeds_and_a_grid_of_the_seed_are_refused():
    sc = load_scenario(CONFIGS / "paper-noisy.yaml", SHORT)
    with pytest.raises(UserError, match="a grid of the noise seed and --seeds 3"):
        build(sc, [parse_grid("noise.seed=1,2")], seeds=3)


def test_the_sweep_file_layout(tmp_path):
    sc = load_scenario(CONFIGS / "paper.yaml", ["simulation.duration=2"])
    path = tmp_path / "s.h5"
    sweep(sc, ["estimator.gamma=100,1000"], out=path, workers=1, command="frictionlab sweep …")
    with h5py.File(path) as f:
        assert f.attrs["format"] == "frictionlab-sweep" and f.attrs["format_version"] == 1
        assert f.attrs["rows_planned"] == f.attrs["rows_done"] == 2
        assert "estimator:" in f.attrs["scenario"]
        grid = json.loads(f.attrs["grid"])
        assert grid["axes"][0] == {
            "path": "estimator.gamma",
            "scale": "list",
            "spec": "estimator.gamma=100,1000",
            "values": [100, 1000],
        }
        rows = f["rows"][()]  # a table: one record per run
        assert rows.dtype.names[:5] == ("row", "point", "estimator.gamma", "seed", "status")
        assert list(rows["estimator.gamma"]) == [100.0, 1000.0]
        assert rows["status"].tolist() == [b"ok", b"ok"] and list(rows["seed"]) == [-1, -1]
        assert json.loads(f["rows"].attrs["units"])["rms_error"] == "m"
        aggregates = f["aggregates"][()]
        assert list(aggregates["runs"]) == [1, 1]
        assert list(aggregates["rms_error.mean"]) == list(rows["rms_error"])
    import pandas as pd

    with h5py.File(path) as f:  # pandas takes the table as it is
        assert list(pd.DataFrame(f["rows"][()])["row"]) == [0, 1]
    assert not list(tmp_path.glob(".*part"))


def test_resuming_skips_finished_runs_and_ends_as_one_sweep(tmp_path, monkeypatch):
    from frictionlab.studies.sweep import executors
    from frictionlab.studies.sweep.run import SweepInterrupted

    sc = load_scenario(CONFIGS / "paper.yaml", ["simulation.duration=3"])
    grids = ["estimator.k=1,10,100", "estimator.gamma=0.5,1000"]  # γ = 0.5 diverges by 3 s
    whole = sweep(sc, grids, out=tmp_path / "whole.h5", workers=1)

    real, calls = executors.run_batch, []

    def interrupted(batch, lanes=False):
        calls.append(batch)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(batch, lanes)

    monkeypatch.setattr(executors, "run_batch", interrupted)
    path = tmp_path / "part.h5"
    with pytest.raises(SweepInterrupted) as stop:  # points one by one: a batch of three runs
        sweep(sc, grids, out=path, workers=1, lanes=0)
    finished = sorted(job[0] for batch in calls[:2] for job in batch)  # the batches that ran
    assert 0 < len(finished) < 6 and (stop.value.done, stop.value.planned) == (len(finished), 6)
    kept = load_sweep(path)  # the file holds every run finished before Ctrl-C
    assert list(kept.table.index) == finished
    monkeypatch.setattr(executors, "run_batch", real)

    ran = []
    again = sweep(sc, grids, out=path, workers=1, on_outcome=lambda row, o: ran.append(row.index))
    assert sorted(ran) == [i for i in range(6) if i not in finished]
    assert list(again.table.loc[finished, "wall_time"]) == list(kept.table["wall_time"])
    columns = [c for c in whole.table.columns if c != "wall_time"]
    assert again.table[columns].equals(whole.table[columns])
    assert again.aggregates.drop(columns=[]).equals(whole.aggregates)

    ran.clear()
    started = []
    sweep(sc, grids, out=path, workers=1, on_outcome=lambda row, o: ran.append(row),
          on_start=lambda plan, done, diverged: started.append((done, diverged)))  # fmt: skip
    assert ran == []  # finished: nothing to run
    # the progress bar of a resumed sweep starts from the file's counts, diverged runs included
    assert started == [(6, int((whole.table["status"] == "diverged").sum()))]
    assert started[0][1] > 0


def test_another_sweep_against_the_file_is_refused_unless_force(tmp_path):
    sc = load_scenario(CONFIGS / "paper.yaml", ["simulation.duration=1"])
    path = tmp_path / "s.h5"
    sweep(sc, ["estimator.k=1,10"], out=path, workers=1)
    with pytest.raises(
        UserError, match=r"holds a run at estimator\.k=10 that this grid leaves out"
    ):
        sweep(sc, ["estimator.k=1,100"], out=path, workers=1)
    with pytest.raises(UserError, match=r"a sweep over estimator\.k, not estimator\.gamma; pass"):
        sweep(sc, ["estimator.gamma=1,10"], out=path, workers=1)
    other = load_scenario(CONFIGS / "paper.yaml", ["simulation.duration=2"])
    with pytest.raises(UserError, match="a sweep of another scenario; pass --force"):
        sweep(other, ["estimator.k=1,10"], out=path, workers=1)
    assert sweep(other, ["estimator.k=1,100"], out=path, workers=1, force=True).rows_done == 2


def test_a_file_that_is_not_a_sweep_is_one_line(tmp_path):
    from frictionlab.store.results import save_run

    sc = load_scenario(CONFIGS / "paper.yaml", ["simulation.duration=1"])
    save_run(simulate(sc), tmp_path / "run.h5")
    (tmp_path / "junk.h5").write_text("not hdf5")
    result = invoke("sweep", CONFIGS / "paper.yaml", "-g", "estimator.k=1,2", "--out",
                 tmp_path / "run.h5")  # fmt: skip
    assert result.exit_code == 2
    assert result.stderr.strip() == (
        f"error: {tmp_path / 'run.h5'}: is a results file of `frictionlab run`, not a sweep file"
    )
    with pytest.raises(UserError, match="unreadable sweep file"):
        load_sweep(tmp_path / "junk.h5")
    with pytest.raises(UserError, match="no such sweep file"):
        load_sweep(tmp_path / "none.h5")


def test_events_of_each_run_and_of_the_file(tmp_path):
    records = []

    class Keep(logging.Handler):
        def emit(self, record):
            records.append(record)

    logger = logging.getLogger("frictionlab")  # the engine's events and the files'
    handler, level = Keep(), logger.level
    logger.addHandler(handler)
    logger.setLevel(logging.INFO)
    try:
        sc = load_scenario(CONFIGS / "paper.yaml", ["simulation.duration=1"])
        sweep(sc, ["estimator.k=1,10"], out=tmp_path / "s.h5", workers=1)
    finally:
        logger.removeHandler(handler)
        logger.setLevel(level)
    points = [r.fields for r in records if r.event == "point_finished"]
    assert [p["index"] for p in points] == [0, 1]
    assert points[1]["values"] == {"estimator.k": "10"} and points[1]["status"] == "ok"
    assert set(points[0]) == {
        "index", "values", "seed", "path", "status", "diverged_at", "samples", "metrics",
        "wall_time",
    }  # fmt: skip
    assert points[0]["path"] is None and points[0]["samples"] == 1000  # no results file kept
    written = [r.fields for r in records if r.event == "file_written"]
    assert written[-1]["kind"] == "sweep file" and written[-1]["size"] > 0
    # at the start, then after the one batch (the two rows are the lanes of one batch of the
    # batched kernel): one event a write
    assert len(written) == 1 + 1


def test_cli_table_json_and_show(tmp_path):
    path = tmp_path / "s.h5"
    args = ["sweep", CONFIGS / "paper.yaml", "simulation.duration=2", "-g",
            "estimator.k=1,100", "--grid", "estimator.gamma=log:10:1000:3", "--out", path]  # fmt: skip
    result = invoke(*args, "--workers", 1)
    assert result.exit_code == 0, result.output
    lines = result.stdout.splitlines()
    assert lines[0] == "paper: sweep of estimator.k (2) × estimator.gamma (3), 6 of 6 runs done"
    assert lines[1].split()[:4] == ["estimator.k", "estimator.gamma", "status", "diverged_at"]
    assert len(lines) == 2 + 1 + 6 + 1 and lines[-1] == f"saved {path} (6 runs)"
    data = json.loads(invoke(*args, "--json", "--workers", 1).stdout)  # resumed: nothing to run
    assert data["rows_done"] == 6 and len(data["table"]) == 6 and len(data["aggregates"]) == 6
    first = data["table"][0]
    assert (first["estimator.k"], first["estimator.gamma"], first["seed"]) == (1, 10, None)
    assert set(first) >= {"status", "diverged_at", "rms_error", "wall_time", "results"}
    shown = invoke("show", path)
    assert shown.exit_code == 0 and "6 of 6 runs done" in shown.stdout
    assert "command: frictionlab sweep" in shown.stdout
    assert json.loads(invoke("show", path, "--json").stdout)["table"] == data["table"]


def test_cli_bad_grid_is_one_line_and_exit_2(tmp_path):
    result = invoke("sweep", CONFIGS / "paper.yaml", "-g", "estimator.gamma=0,1", "--out",
                 tmp_path / "s.h5")  # fmt: skip
    assert result.exit_code == 2
    assert result.stderr.strip().splitlines() == [
        "error: --grid estimator.gamma=0,1 (value 0): estimator.gamma: must be > 0 (got 0)"
    ]
    assert not (tmp_path / "s.h5").exists()
    result = invoke("sweep", CONFIGS / "paper.yaml", "--out", tmp_path / "s.h5")
    assert result.exit_code == 2 and "give at least one --grid" in result.stderr


def test_cli_ctrl_c_says_how_far_and_how_to_resume(tmp_path, monkeypatch):
    from frictionlab.studies.sweep import executors

    real, calls = executors.run_batch, []

    def interrupted(batch, lanes=False):
        calls.append(batch)
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(batch, lanes)

    monkeypatch.setattr(executors, "run_batch", interrupted)
    path = tmp_path / "s.h5"
    result = invoke("sweep", CONFIGS / "paper.yaml", "simulation.duration=1", "-g",
                 "estimator.k=1,10,100", "--workers", 1, "--lanes", 0, "--out", path,
                 "--force")  # fmt: skip
    assert result.exit_code == 130
    lines = result.stderr.strip().splitlines()
    done = len(calls[0])
    assert lines[-2] == f"interrupted: {done} of 3 runs done, saved in {path}"
    assert lines[-1].startswith("resume with: frictionlab sweep ") and "--force" not in lines[-1]
    assert f"--out={path}" in lines[-1] and "--grid=estimator.k=1,10,100" in lines[-1]
    assert load_sweep(path).rows_done == done


def test_a_full_disk_is_one_line(tmp_path, monkeypatch):
    from frictionlab.studies.sweep.store import SweepFile

    def full(self, f):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(SweepFile, "_write", full)
    path = tmp_path / "s.h5"
    result = invoke("sweep", CONFIGS / "paper.yaml", "simulation.duration=1", "-g",
                 "estimator.k=1,10", "--workers", 1, "--out", path, "--quiet")  # fmt: skip
    assert result.exit_code == 2
    assert result.stderr.strip().splitlines() == [
        f"error: {path}: no space left on device (wrote 0.00 MB); nothing was replaced"
    ]
    assert list(tmp_path.iterdir()) == []


def test_progress_bar_shows_done_rate_and_diverged():
    import io

    from rich.console import Console

    from frictionlab.cli.progress import Bar

    out = io.StringIO()
    console = Console(file=out, force_terminal=True, width=120)
    with Bar(4, done=1, console=console, description="sweep") as bar:
        bar.advance()
        bar.advance(diverged=True)
        bar.log("a line above the bar")
    text = out.getvalue()
    assert "3/4" in text and "1 diverged" in text and "a line above the bar" in text
    assert "runs/s" in text
    resumed = io.StringIO()
    with Bar(4, done=3, diverged=2, console=Console(file=resumed, force_terminal=True)):
        pass
    assert "2 diverged" in resumed.getvalue()  # the runs of before an interrupt count
    quiet = Bar(4, enabled=False)
    with quiet:
        quiet.advance(diverged=True)  # a no-op bar still counts
    assert quiet.diverged == 1


def test_view_selects_runs_of_a_sweep(tmp_path):
    from frictionlab.viewer.sweeps import runs_of, select

    sc = load_scenario(CONFIGS / "paper-noisy.yaml", ["simulation.duration=1"])
    path = tmp_path / "s.h5"
    result = sweep(sc, ["estimator.k=1,10,100"], seeds=10, out=path, workers=1)
    rows, note = select(result, ["estimator.k=10"])
    assert rows == list(range(10, 20)) and note == ""
    rows, note = select(result, ["seed=3"])
    assert rows == [2, 12, 22]
    rows, note = select(result)  # 30 runs: one seed per point
    assert rows == [0, 10, 20]
    assert "showing 3 of 30, leaving out 27 runs of other seeds" in note
    rows, note = select(result, limit=2)
    assert rows == [0, 10] and "1 points and the other seeds" in note
    (run,) = runs_of(result, [12])  # simulated again: bit for bit
    assert run.metrics["rms_error"] == result.table.loc[12, "rms_error"]
    with pytest.raises(UserError, match=r"not a value of estimator\.k"):
        select(result, ["estimator.k=7"])
    with pytest.raises(UserError, match="gamma is not an axis of this sweep"):
        select(result, ["gamma=7"])


def test_variant_axis_labels_round_trip(tmp_path):
    sc = load_scenario(CONFIGS / "paper.yaml", ["simulation.duration=1"])
    result = sweep(sc, ["estimator=kalman,levant:order=2"], out=tmp_path / "s.h5", workers=1)
    assert list(result.table["estimator"]) == ["kalman", "levant:order=2"]
    estimator = result.point_scenario(1).estimator
    assert (
        estimator.model_dump()
        == type(estimator).model_validate(parse_variant("levant:order=2").section()).model_dump()
    )
    assert (estimator.kind, estimator.order) == ("levant", 2)


def test_view_of_a_sweep_writes_the_selected_runs_to_one_recording(tmp_path):
    from test_viewer import check_matches, read_rrd

    import frictionlab

    sc = load_scenario(CONFIGS / "paper.yaml", ["simulation.duration=1"])
    path = tmp_path / "s.h5"
    sweep(sc, ["estimator.k=1,10", "estimator.gamma=100,1000"], out=path, workers=1)
    rrd = tmp_path / "s.rrd"
    result = invoke("view", path, "--where", "estimator.gamma=1000", "--rrd", rrd)
    assert result.exit_code == 0, result.output
    assert "simulated 2 run(s) again from the sweep file" in result.stderr
    entities, static = read_rrd(rrd)
    assert sorted(e for e in entities if e.startswith("/runs/")) == [
        "/runs/paper-k-1-gamma-1000",
        "/runs/paper-k-10-gamma-1000",
    ]
    again = frictionlab.load_sweep(path)  # the library's own name for it
    assert (again.table.loc[3, "estimator.k"], again.table.loc[3, "estimator.gamma"]) == (10, 1000)
    expected = simulate(again.point_scenario(3))  # what `run` of that point records
    check_matches(entities, static, expected, "paper-k-10-gamma-1000", "paper k=10, gamma=1000")
    bad = invoke("view", path, "--where", "estimator.gamma=7", "--rrd", tmp_path / "t.rrd")
    assert bad.exit_code == 2 and "not a value of estimator.gamma" in bad.stderr


def test_a_long_run_gets_a_bar_of_simulated_time_only_on_a_terminal(monkeypatch):
    import sys

    from frictionlab.cli.progress import run_bar

    long = load_scenario(CONFIGS / "paper.yaml", ["simulation.duration=3000"])
    short = load_scenario(CONFIGS / "paper.yaml")
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True, raising=False)
    bar, on_chunk, seconds = run_bar(long)
    assert bar.enabled and on_chunk is not None and seconds == 3000 / 200
    assert run_bar(short)[1] is None  # 300,000 samples: over before a bar would show
    assert run_bar(long, off=True)[1] is None  # --quiet, --json or a viewer
    monkeypatch.setattr(sys.stderr, "isatty", lambda: False, raising=False)
    assert run_bar(long)[1] is None


def test_a_grid_extended_runs_only_its_new_points(tmp_path):
    """Values added to a grid, or seeds added: the file's runs are kept (bit-identical, not run
    again) and only the new rows run; the result equals the larger sweep made from scratch."""
    sc = load_scenario(CONFIGS / "paper-noisy.yaml", ["simulation.duration=0.5"])
    path, fresh = tmp_path / "s.h5", tmp_path / "fresh.h5"
    small = sweep(sc, ["estimator.k=1,10"], seeds=2, out=path, workers=1)
    ran, notes = [], []
    grown = sweep(
        sc,
        ["estimator.k=1,3,10"],
        seeds=3,
        out=path,
        workers=1,
        on_outcome=lambda row, o: ran.append(row),
        notify=notes.append,
    )
    whole = sweep(sc, ["estimator.k=1,3,10"], seeds=3, out=fresh, workers=1)

    def keys(table) -> set:
        return set(zip(table["estimator.k"], table["seed"]))

    old, new = keys(small.table), keys(whole.table)
    assert len(old) == 4 and len(new) == 9 and old < new
    ran_keys = {(float(grown.table.loc[r.index, "estimator.k"]), r.seed) for r in ran}
    assert ran_keys == new - old  # only the new points and seeds ran
    assert any(n.startswith(f"extending {path}: its 4 runs kept") for n in notes), notes
    columns = [c for c in whole.table.columns if c != "wall_time"]
    assert grown.table[columns].equals(whole.table[columns])
    kept = grown.table.set_index(["estimator.k", "seed"]).loc[sorted(old)]
    before = small.table.set_index(["estimator.k", "seed"]).loc[sorted(old)]
    assert list(kept["wall_time"]) == list(before["wall_time"])  # the same runs, not new ones
