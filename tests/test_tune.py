"""`frictionlab tune`: the search space and the objective's total order, a trial as the run it
names, the tuner against a grid on the paper's example, resuming, recovery of a trial whose
heartbeat stopped, the confirmation, and bad input as one line."""

import json
import math
import time

import optuna
import pytest
import sqlalchemy
from conftest import CONFIGS, invoke, one_error_line, scenario

from frictionlab.base.errors import UserError
from frictionlab.figures.study import load_study_data
from frictionlab.loop.simulate import simulate
from frictionlab.store.scenarios import load_scenario
from frictionlab.studies.statistics import quantile_interval
from frictionlab.studies.sweep import run_sweep
from frictionlab.studies.tune import study as store
from frictionlab.studies.tune import tune
from frictionlab.studies.tune.confirm import EPSILON, perturbed
from frictionlab.studies.tune.objective import (
    DIVERGED,
    Outcome,
    decode,
    parse_objective,
    score,
)
from frictionlab.studies.tune.space import parse_param, parse_space

SHORT = ("simulation.duration=20", "metrics.steady_after=5")  # a quick noise-free case
KG = ["estimator.k=1:1000:log", "estimator.gamma=10:1e5:log"]
BUDGET = 60  # trials against the 6 × 6 grid: TPE gets there by trial 28-44 at sampler seeds 0-2


def ok(value: float, horizon: float = 10.0) -> Outcome:
    return Outcome("ok", math.nan, horizon, {"rms_error_steady": value, "control_variation": 2.0})


def diverged(at: float, horizon: float = 10.0) -> Outcome:
    return Outcome("diverged", at, horizon, {"rms_error_steady": 1e9, "control_variation": 1e9})


# ---------------------------------------------------------------- the objective


def test_a_weighted_sum_is_the_sum_of_the_weighted_metrics():
    obj = parse_objective("rms_error_steady+1e-4*control_variation")
    assert obj.terms == ((1.0, "rms_error_steady"), (1e-4, "control_variation"))
    assert obj.value({"rms_error_steady": 0.5, "control_variation": 2.0}) == 0.5 + 2e-4
    minus = parse_objective("rms_error - 0.5*final_position")
    assert minus.value({"rms_error": 1.0, "final_position": 4.0}) == -1.0


def test_the_trial_value_is_the_mean_or_the_quantile_of_its_runs():
    runs = [ok(v) for v in (1.0, 2.0, 3.0, 10.0)]
    assert score(parse_objective(None), runs) == (4.0, False)
    assert score(parse_objective(None, 0.5), runs) == (2.5, False)


def test_divergence_orders_trials_worst_first_then_by_count_then_by_time():
    obj = parse_objective(None)
    fine = score(obj, [ok(100.0), ok(1e6)])[0]
    late = score(obj, [ok(0.1), diverged(9.0)])[0]
    early = score(obj, [ok(0.1), diverged(1.0)])[0]
    two_late = score(obj, [diverged(9.9), diverged(9.9)])[0]
    assert fine < DIVERGED < late < early < two_late
    assert decode(late) == (1, pytest.approx(0.9))
    assert decode(two_late) == (2, pytest.approx(0.99))
    assert decode(fine) == (0, pytest.approx(math.nan, nan_ok=True))
    # the share is of each run's own horizon: 9 s of 10 and 90 s of 100 rank equal
    assert score(obj, [ok(0.1), diverged(90.0, 100.0)])[0] == pytest.approx(late)


def test_an_aggregate_at_the_diverged_tier_is_clamped_below_it():
    run = Outcome("ok", math.nan, 1.0, {"control_variation": 5e12})
    value, clamped = score(parse_objective("control_variation"), [run])
    assert clamped and value < DIVERGED


def test_a_quantile_interval_covers_by_order_statistics():
    # n = 20, median, 95 %: the classic ranks 6 and 15 (binomial(20, 0.5): 0.9586 coverage)
    iv = quantile_interval(range(1, 21), 0.5)
    assert (iv.low, iv.high, iv.value) == (6.0, 15.0, 10.5)
    assert math.isnan(quantile_interval([1.0, 2.0, 3.0], 0.5).low)  # too few for 95 %


# ---------------------------------------------------------------- the space


def test_a_param_is_a_range_of_a_scenario_value():
    p = parse_param("estimator.gamma=10:1e5:log")
    assert (p.path, p.low, p.high, p.log) == ("estimator.gamma", 10.0, 1e5, True)
    assert parse_param("controller.kp=0.5:20").log is False
    space = parse_space(["controller.kd=0.1:10", "estimator.k=1:10"], scenario("paper"))
    assert [q.path for q in space] == ["controller.kd", "estimator.k"]


@pytest.mark.parametrize(
    ("spec", "says"),
    [
        ("estimator.k", "expected PATH=LOW:HIGH"),
        ("estimator.k=1", "expected PATH=LOW:HIGH"),
        ("estimator.k=a:2", "LOW 'a' is not a number"),
        ("estimator.k=5:5", "LOW must be below HIGH"),
        ("estimator.k=10:1", "LOW must be below HIGH"),
        ("estimator.k=0:10:log", "a log range needs LOW > 0"),
        ("estimator.k=-1:10:log", "a log range needs LOW > 0"),
        ("estimator.k=1:10:cubic", "expected log or int"),
        ("estimator.kk=1:10", "no value estimator.kk in the scenario"),
        ("estimator.k=-5:10", "must be > 0"),
        ("name=1:2", "not a number"),
    ],
)
def test_a_bad_param_is_one_line_and_exit_2(spec, says, tmp_path):
    result = invoke("tune", CONFIGS / "paper.yaml", "-p", spec, "--study", tmp_path / "s.db")
    line = one_error_line(result)
    assert line.startswith("error: --param") and says in line, line
    assert not (tmp_path / "s.db").exists()


@pytest.mark.parametrize(
    ("args", "says"),
    [
        (["--objective", "rms_eror_steady"], "did you mean rms_error_steady?"),
        (["--objective", "rms_error+"], "expected METRIC or a weighted sum"),
        (["--objective", "2*rms_error rms_error_steady"], "expected METRIC or a weighted sum"),
        (["--quantile", "1.5"], "--quantile must be between 0 and 1"),
        (["--sampler", "bayes"], "--sampler bayes: expected one of tpe, cmaes, grid, random"),
        (["--trials", "0"], "--trials must be between 1"),
        (["--horizon", "50"], "--horizon 50: rms_error_steady: no sample"),
    ],
)
def test_other_bad_input_is_one_line_and_exit_2(args, says, tmp_path):
    result = invoke(
        "tune", CONFIGS / "paper.yaml", "-p", KG[0], *args, "--study", tmp_path / "s.db"
    )
    line = one_error_line(result)
    assert says in line, line


def test_a_study_that_is_a_folder_is_refused(tmp_path):
    result = invoke("tune", CONFIGS / "paper.yaml", "-p", KG[0], "--study", tmp_path)
    assert "is a directory" in one_error_line(result)


def test_a_study_that_is_not_a_database_is_refused(tmp_path):
    bad = tmp_path / "s.db"
    bad.write_text("not sqlite")
    result = invoke("tune", CONFIGS / "paper.yaml", "-p", KG[0], "--study", bad)
    assert "not an SQLite database" in one_error_line(result)


def racing_storage(monkeypatch, error):
    """optuna's RDBStorage as it fails when another process (a reader of the study, outside
    FILE.lock) creates a new database's tables at the same moment: the other one's tables are
    made, then this one's insert fails with `error`. The calls made are listed."""
    real, calls = optuna.storages.RDBStorage, []

    def racing(url, **kw):
        calls.append(url)
        if len(calls) == 1:
            real(url)  # the other process's: the tables and their version row are there
            raise error
        return real(url, **kw)

    monkeypatch.setattr(optuna.storages, "RDBStorage", racing)
    return calls


def test_a_study_whose_tables_another_process_was_creating_is_opened_again(tmp_path, monkeypatch):
    unique = Exception("UNIQUE constraint failed: alembic_version.version_num")
    calls = racing_storage(monkeypatch, sqlalchemy.exc.IntegrityError("INSERT", {}, unique))
    rdb = store.storage(tmp_path / "s.db")
    assert len(calls) == 2
    monkeypatch.undo()  # optuna's own type checks again
    study = optuna.create_study(study_name=store.STUDY_NAME, storage=rdb)
    study.enqueue_trial({"x": 1.0})
    assert len(study.get_trials()) == 1  # a working study


def test_a_study_that_fails_otherwise_is_not_opened_again(tmp_path, monkeypatch):
    calls = racing_storage(
        monkeypatch, sqlalchemy.exc.OperationalError("PRAGMA", {}, OSError("disk I/O error"))
    )
    with pytest.raises(UserError, match="cannot open it as a study"):
        store.storage(tmp_path / "s.db")
    assert len(calls) == 1


# ---------------------------------------------------------------- the tuner


@pytest.fixture(scope="module")
def tuned(tmp_path_factory):
    """The paper's noise-free example over 300 s, (k, γ) tuned in 60 trials, in this process."""
    path = tmp_path_factory.mktemp("tune") / "kg.db"
    sc = scenario("paper")
    return sc, tune(sc, KG, trials=BUDGET, study=path, workers=1, confirm_top=2)


def test_a_trial_is_the_run_its_overrides_name(tuned):
    _, result = tuned
    best = result.best
    run = simulate(scenario("paper", *result.overrides()))
    assert run.metrics["rms_error_steady"] == best.tuned  # bit for bit
    assert best.repeats is True  # the confirmation ran it again: the same bits
    assert best.interval.n == 1
    assert best.interval.low <= best.value <= best.interval.high
    assert not best.fragile and best.spread < 1e-3


def test_the_tuner_finds_at_least_the_best_of_a_grid(tuned, tmp_path):
    """The budget of this small case: 60 trials against a 6 × 6 log grid (36 runs) of the same
    ranges; the tuner's best is at least as good (benchmarks/tune.py: against 20 × 20)."""
    sc, result = tuned
    grid = run_sweep(
        sc,
        ["estimator.k=log:1:1000:6", "estimator.gamma=log:10:1e5:6"],
        out=tmp_path / "grid.h5",
        workers=1,
    )
    best_cell = float(grid.aggregates["rms_error_steady.mean"].min())
    assert len(result.trials) == BUDGET
    assert result.trials[0].value <= best_cell, (result.trials[0].value, best_cell)


def test_the_same_command_resumes_and_runs_only_the_missing_trials(tmp_path):
    sc = scenario("paper", *SHORT)
    path = tmp_path / "s.db"
    first = tune(sc, KG, trials=3, study=path, workers=1, confirm_top=1)
    again = tune(sc, KG, trials=5, study=path, workers=1, confirm_top=1)
    st = optuna.load_study(study_name=store.STUDY_NAME, storage=f"sqlite:///{path}")
    assert [t.state.name for t in st.trials] == ["COMPLETE"] * 5
    assert {t.number for t in first.trials} < {t.number for t in again.trials}
    # the first three are those of the first command, untouched
    by_number = {t.number: t.value for t in again.trials}
    assert all(by_number[t.number] == t.value for t in first.trials)
    # once complete, the same command runs nothing: the confirmation is the one stored
    done = tune(sc, KG, trials=5, study=path, workers=1, confirm_top=1)
    assert done.best == again.best


def test_a_study_of_other_settings_is_refused_without_force(tmp_path):
    sc = scenario("paper", *SHORT)
    path = tmp_path / "s.db"
    tune(sc, KG, trials=1, study=path, workers=1, confirm_top=1)
    with pytest.raises(UserError, match=r"a study of another tuning \(its params differ"):
        tune(sc, KG[:1], trials=1, study=path, workers=1)
    redone = tune(sc, KG[:1], trials=1, study=path, workers=1, force=True, confirm_top=1)
    assert len(redone.trials) == 1


def test_a_trial_whose_heartbeat_stopped_is_run_again_with_its_runs(tmp_path):
    """A trial of another machine (its owner is not this host) whose heartbeat is older than the
    grace period: failed, and a copy with its parameters and its finished runs completes it."""
    sc = scenario("paper-noisy", *SHORT)
    path = tmp_path / "s.db"
    tune(sc, KG, seeds=2, trials=1, study=path, workers=1, confirm_top=1, heartbeat=1, grace=1)
    st = optuna.load_study(study_name=store.STUDY_NAME, storage=store.storage(path, 1, 1))
    done = st.trials[0]
    orphan = st.ask({k: v for k, v in done.distributions.items()})
    st._storage.set_trial_system_attr(orphan._trial_id, store.OWNER, "elsewhere:1:1")
    st._storage.record_heartbeat(orphan._trial_id)
    run = {**done.user_attrs[store.RUN + "h0:s1"], "wall_time": 123.0}  # marked as not re-run
    st._storage.set_trial_user_attr(orphan._trial_id, store.RUN + "h0:s1", run)
    time.sleep(2.5)
    said = []
    result = tune(sc, KG, seeds=2, trials=3, study=path, workers=1, confirm_top=1,
                  heartbeat=1, grace=1, notify=said.append)  # fmt: skip
    assert any(f"trial {orphan.number}: no heartbeat for too long" in s for s in said), said
    states = [t.state.name for t in st.get_trials()]
    assert states.count("COMPLETE") == 3 and states.count("FAIL") == 1
    retry = next(t for t in st.get_trials() if t.system_attrs.get(store.RETRY_OF) == orphan.number)
    assert retry.params == orphan.params
    assert retry.user_attrs[store.RUN + "h0:s1"]["wall_time"] == 123.0  # carried, not run again
    assert retry.user_attrs["runs"] == 2 and len(result.trials) == 3


def test_the_confirmation_perturbs_floats_at_roundoff_only():
    space = parse_space(
        ["estimator.lipschitz=1:10", "estimator.order=1:2:int"],
        scenario("paper", "estimator=levant"),
    )
    out = perturbed(space, {"estimator.lipschitz": 3.0, "estimator.order": 2}, EPSILON)
    assert out["estimator.order"] == 2
    assert out["estimator.lipschitz"] != 3.0 and abs(out["estimator.lipschitz"] / 3.0 - 1.0) < 2e-12


def test_the_command_prints_overrides_a_table_and_writes_a_scenario(tmp_path):
    path = tmp_path / "s.db"
    result = invoke(
        "tune", CONFIGS / "paper.yaml", *SHORT, "-p", KG[0], "-p", KG[1], "--trials", "4",
        "--workers", "1", "--confirm-top", "1", "--study", path,
    )  # fmt: skip
    assert result.exit_code == 0, result.stderr
    assert "best: trial" in result.stdout and "estimator.k=" in result.stdout
    best_yaml = tmp_path / "s-best.yaml"
    overrides = result.stdout.split("best: trial", 1)[1].splitlines()[1].split()
    written = load_scenario(best_yaml)
    assert written == load_scenario(CONFIGS / "paper.yaml", [*SHORT, *overrides])
    as_json = invoke(
        "tune", CONFIGS / "paper.yaml", *SHORT, "-p", KG[0], "-p", KG[1], "--trials", "4",
        "--workers", "1", "--confirm-top", "1", "--study", path, "--json",
    )  # fmt: skip
    data = json.loads(as_json.stdout)
    assert data["best"]["overrides"] == overrides and data["trials"] == 4
    assert data["best"]["value"] == data["confirmed"][0]["value"]


def test_a_study_is_plotted_history_importances_and_slices(tuned, tmp_path):
    _, result = tuned
    done = invoke("plot", result.path, "--out", tmp_path)
    assert done.exit_code == 0, done.stderr
    figure = tmp_path / f"{result.path.stem}-study.png"
    assert figure.stat().st_size > 10_000
    data = load_study_data(result.path)
    assert data.numbers == sorted(t.number for t in result.trials)
    assert set(data.importances) == {"estimator.k", "estimator.gamma"}
    assert sum(data.importances.values()) == pytest.approx(1.0)
    line = one_error_line(invoke("plot", result.path, "--window", "0:1", "--out", tmp_path))
    assert "--window: not for a study" in line


def test_the_grid_sampler_takes_the_sweeps_grid_and_cmaes_runs(tmp_path):
    sc = scenario("paper", *SHORT)
    grid = tune(sc, KG, trials=10, study=tmp_path / "g.db", sampler="grid", workers=1,
                confirm_top=1)  # fmt: skip
    points = {(t.params["estimator.k"], t.params["estimator.gamma"]) for t in grid.trials}
    assert points == {(k, g) for k in (1.0, 31.6227766017, 1000.0) for g in (10.0, 1000.0, 1e5)}
    assert "--sampler grid: 9 points" in grid.notes[0]
    cma = tune(sc, KG, trials=3, study=tmp_path / "c.db", sampler="cmaes", workers=1,
               confirm_top=1)  # fmt: skip
    assert len(cma.trials) == 3
