"""`frictionlab tune` as processes: a SIGKILLed tuning resumes with no trial lost or run twice
(the killed trial's finished runs carried over, not run again), a Ctrl-C queues its trial again
at once, two processes share one study to exactly its number of trials, and a Dask cluster runs
trials that are the runs they name."""

import os
import signal
import subprocess
import sys
import time

import optuna
import pytest
from conftest import CONFIGS, ROOT

from frictionlab.loop.simulate import simulate
from frictionlab.store.scenarios import load_scenario
from frictionlab.studies.tune import study as store
from frictionlab.studies.tune import tune
from frictionlab.studies.tune.objective import Outcome, parse_objective, score

pytestmark = pytest.mark.slow  # every test here starts processes

# runs of ~0.35 s each (1500 s of the paper's loop), 3 seeds a trial. The ranges are inside the
# band that tracks or diverges late (checked at their corners over 5 seeds), so that every trial
# lasts ~1 s: a trial whose runs diverge within milliseconds would leave the tests that stop a
# tuning mid-trial no moment to find it in, and one that did happened to be the only long trial.
ARGS = [
    "simulation.duration=1500", "-p", "estimator.k=60:150:log", "-p", "estimator.gamma=3000:6000:log",
    "--seeds", "3", "--workers", "1", "--confirm-top", "1", "--confirm-seeds", "2",
]  # fmt: skip
EVENTS = ("study ", "resuming ", "trial ", "confirming ", "waiting ", "note: ")


def command(study, trials: int) -> list[str]:
    return [
        sys.executable, "-m", "frictionlab", "tune", str(CONFIGS / "paper-noisy.yaml"), *ARGS,
        "--trials", str(trials), "--study", str(study),
    ]  # fmt: skip


def start(study, trials: int) -> subprocess.Popen:
    return subprocess.Popen(
        command(study, trials), cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )


def load(study):
    return optuna.load_study(study_name=store.STUDY_NAME, storage=store.storage(study))


def wait_for(study, ready, proc: subprocess.Popen, timeout: float = 180.0):
    """Poll the study until `ready(trials)` holds (the first run compiles the kernel), while
    `proc`, the tuning under test, runs."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if proc.poll() is not None:  # it ended before the moment was seen: say how, at once
            _, err = proc.communicate()
            raise AssertionError(f"the tuning ended ({proc.returncode}) first: {err[-2000:]}")
        if study.exists():
            try:
                trials = load(study).get_trials(deepcopy=False)
            except Exception:  # being created by the process under test
                trials = []
            found = ready(trials)
            if found:
                return found
        time.sleep(0.2)
    raise AssertionError("the tuning did not get there in time")


def mid_trial(trials):
    """A RUNNING trial with some but not all of its runs recorded, once one trial is COMPLETE."""
    if not any(t.state.name == "COMPLETE" for t in trials):
        return None
    for t in trials:
        if t.state.name == "RUNNING" and 0 < len(store.runs_of(t)) < 3:
            return t
    return None


def clean(stderr: str) -> None:
    """One line per event on stderr, and nothing else (no warning of optuna's, no traceback)."""
    lines = [line for line in stderr.splitlines() if line.strip()]
    assert lines and all(line.startswith(EVENTS) for line in lines), stderr


def check_complete(study, trials: int):
    st = load(study)
    states = [t.state.name for t in st.get_trials()]
    assert states.count("COMPLETE") == trials, states
    assert "RUNNING" not in states and "WAITING" not in states, states
    done = st.get_trials(states=(optuna.trial.TrialState.COMPLETE,))
    params = [tuple(sorted(t.params.items())) for t in done]
    assert len(set(params)) == len(params)  # no trial counted twice
    assert all(t.user_attrs["runs"] == 3 for t in done)
    return st


def test_a_killed_tuning_resumes_with_no_trial_lost_or_run_twice(tmp_path):
    study = tmp_path / "s.db"
    proc = start(study, 4)
    try:
        killed = wait_for(study, mid_trial, proc)
        proc.send_signal(signal.SIGKILL)
        proc.wait(30)
    finally:
        if proc.poll() is None:
            proc.kill()
    st = load(study)
    before = st.trials[killed.number]
    carried = store.runs_of(before)
    assert before.state.name in ("RUNNING",)  # left so by the kill
    again = subprocess.run(command(study, 4), cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert again.returncode == 0, again.stderr
    clean(again.stderr)
    assert f"trial {killed.number}: its process is gone; queued again with its " in again.stderr
    st = check_complete(study, 4)
    failed = [t for t in st.get_trials() if t.state.name == "FAIL"]
    assert [t.number for t in failed] == [killed.number]
    retry = next(t for t in st.get_trials() if t.system_attrs.get(store.RETRY_OF) == killed.number)
    assert retry.state.name == "COMPLETE" and retry.params == before.params
    runs = store.runs_of(retry)
    assert len(runs) == 3
    for key, run in carried.items():  # the finished runs were carried, not run again
        assert runs[key]["wall_time"] == run["wall_time"]
    assert "best: trial" in again.stdout


def test_a_ctrl_c_queues_its_trial_again_and_says_how_to_resume(tmp_path):
    study = tmp_path / "s.db"
    proc = start(study, 3)
    try:
        interrupted = wait_for(study, mid_trial, proc)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, err
    assert f"interrupted: 1 of 3 trials complete, saved in {study}" in err
    resume = next(line for line in err.splitlines() if line.startswith("resume with: "))
    st = load(study)
    assert st.trials[interrupted.number].state.name == "FAIL"
    waiting = [t for t in st.get_trials() if t.state.name == "WAITING"]
    assert [t.system_attrs[store.RETRY_OF] for t in waiting] == [interrupted.number]
    again = subprocess.run(
        resume.removeprefix("resume with: ").replace("frictionlab", f"{sys.executable} -m frictionlab", 1),
        shell=True, cwd=ROOT, capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert again.returncode == 0, again.stderr
    check_complete(study, 3)


def test_two_processes_share_one_study(tmp_path):
    study = tmp_path / "s.db"
    procs = [start(study, 6), start(study, 6)]
    outs = []
    try:
        for p in procs:
            outs.append(p.communicate(timeout=600))
    finally:
        for p in procs:
            if p.poll() is None:
                p.kill()
    assert [p.returncode for p in procs] == [0, 0], [e for _, e in outs]
    for _, err in outs:
        clean(err)
    st = check_complete(study, 6)
    assert not [t for t in st.get_trials() if t.state.name == "FAIL"]
    owners = {t.system_attrs[store.OWNER] for t in st.get_trials()}
    assert len(owners) == 2  # both worked on it
    assert {p.pid for p in procs} == {int(o.split(":")[1]) for o in owners}
    bests = [out.split("best: trial", 1)[1].splitlines()[:2] for out, _ in outs]
    assert bests[0] == bests[1]  # the same confirmed best, read from the study by the later one
    assert os.path.exists(str(study) + ".lock")


def test_a_dask_cluster_runs_trials_that_are_the_runs_they_name(tmp_path):
    distributed = pytest.importorskip("distributed")
    short = ["simulation.duration=20", "metrics.steady_after=5"]
    sc = load_scenario(CONFIGS / "paper.yaml", short)
    space = ["estimator.k=1:1000:log", "estimator.gamma=10:1e5:log"]
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
        dashboard_address=None,
    ) as cluster:  # fmt: skip
        result = tune(sc, space, trials=4, study=tmp_path / "s.db", executor="dask",
                      scheduler=cluster.scheduler_address, confirm_top=1)  # fmt: skip
    assert len(result.trials) == 4
    objective = parse_objective(None)
    for t in result.trials:
        overrides = [f"{k}={v!r}" for k, v in t.params.items()]
        run = simulate(load_scenario(CONFIGS / "paper.yaml", [*short, *overrides]))
        outcome = Outcome(run.status, run.diverged_at, 20.0, run.metrics)
        assert score(objective, [outcome])[0] == t.value  # bit for bit
