"""Results files: the layout of docs/results.md, atomic writes, and re-running from a file."""

import hashlib
import math
import os

import h5py
import numpy as np
import pytest

import frictionlab
from frictionlab import results
from frictionlab.errors import UserError
from tests.conftest import scenario

SIGNALS = ("position", "position_measured", "position_ref", "velocity", "velocity_ref",
           "velocity_estimate", "control", "friction", "friction_estimate", "bristle",
           "bristle_estimate", "weights", "estimator/theta", "estimator/epsilon",
           "estimator/filter_error")


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    run = frictionlab.simulate(scenario("paper", "estimator.gamma=2000", "estimator.k=100",
                                        "simulation.duration=20", "noise.std=0.01"))
    path = frictionlab.save_run(run, tmp_path_factory.mktemp("r") / "run.h5")
    return run, path


def test_layout_follows_results_md(saved):
    run, path = saved
    with h5py.File(path) as f:
        a = f.attrs
        assert a["format"] == "frictionlab-run" and a["format_version"] == 1
        assert a["frictionlab_version"] == frictionlab.__version__
        assert a["created"].endswith("+00:00")
        assert a["scenario_sha256"] == hashlib.sha256(a["scenario"].encode()).hexdigest()
        assert a["status"] in ("ok", "diverged") and a["samples"] == run.samples
        assert math.isnan(a["diverged_at"]) == (a["status"] == "ok")
        assert "numba" in a["versions"]
        n = f["time"].shape[0]
        assert n == 2000 and f["time"].dtype == np.float64
        np.testing.assert_allclose(f["time"][:3], [0.0, 0.01, 0.02])
        for name in SIGNALS:
            ds = f["signals"][name]
            assert ds.shape[0] == n and ds.attrs["units"] and ds.attrs["description"], name
            assert ds.dims[0][0].name == "/time", name
        assert f["signals/weights"].shape == (n, 5)
        assert set(f["metrics"].attrs) >= {"rms_error", "max_error", "rms_error_steady",
                                           "rms_velocity_error", "rms_friction_error",
                                           "rms_control", "control_variation"}


def test_load_run_round_trip_and_rerun_is_bit_identical(saved):
    run, path = saved
    back = frictionlab.load_run(path)
    assert back.status == run.status
    np.testing.assert_equal(back.metrics, run.metrics)  # NaN == NaN here
    for name in SIGNALS:
        np.testing.assert_array_equal(back.signals[name], run.signals[name], err_msg=name)
    again = frictionlab.simulate(back.scenario)  # the file carries all it takes to re-run it
    np.testing.assert_equal(again.metrics, run.metrics)
    np.testing.assert_array_equal(again.signals["position"], run.signals["position"])


def test_a_failed_write_leaves_no_file(tmp_path, saved, monkeypatch):
    run, _ = saved
    target = tmp_path / "never.h5"

    def broken(f, run, compression):
        f.create_dataset("time", data=np.zeros(3))
        raise KeyboardInterrupt  # the user hits Ctrl-C mid-write

    monkeypatch.setattr(results, "_write", broken)
    with pytest.raises(KeyboardInterrupt):
        results.save_run(run, target)
    assert list(tmp_path.iterdir()) == []


def test_stale_partial_files_of_dead_writers_are_removed(tmp_path, saved):
    run, _ = saved
    dead = tmp_path / ".old.h5.frictionlab-999999999.part"  # no such PID
    alive = tmp_path / f".busy.h5.frictionlab-{os.getpid()}.part"
    theirs = [tmp_path / ".thesis.2024.part", tmp_path / ".x.frictionlab-99999999999999999999.part"]
    for f in [dead, alive, *theirs]:
        f.write_bytes(b"half")
    results.save_run(run, tmp_path / "new.h5")
    assert not dead.exists() and alive.exists()  # a user's own files, and no-PIDs, are kept
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([alive.name, "new.h5",
                                                                 *(f.name for f in theirs)])


def test_a_long_file_name_is_written(tmp_path, saved):
    run, _ = saved
    target = tmp_path / ("r" * 250 + ".h5")  # 253 bytes: its temporary name gets a hash
    results.save_run(run, target)
    assert results.load_run(target).rows == run.rows
    assert sorted(p.name for p in tmp_path.iterdir()) == [target.name]


def test_no_overwrite_without_force(tmp_path, saved):
    run, _ = saved
    path = results.save_run(run, tmp_path / "a.h5")
    with pytest.raises(UserError, match="exists; pass --force"):
        results.save_run(run, path)
    results.save_run(run, path, force=True)


def test_default_names_never_collide(tmp_path):
    first = results.default_path("paper", tmp_path)
    first.write_bytes(b"")
    second = results.default_path("paper", tmp_path)
    assert second != first and second.name.startswith("paper-") and second.suffix == ".h5"
    dotted = results.default_path("paper.v2", tmp_path)  # names may hold dots
    assert dotted.name.startswith("paper.v2-") and dotted.name.endswith(".h5")


def test_newer_format_is_refused(tmp_path, saved):
    _, path = saved
    copy = tmp_path / "future.h5"
    copy.write_bytes(path.read_bytes())
    with h5py.File(copy, "a") as f:
        f.attrs["format_version"] = 99
    with pytest.raises(UserError, match="format_version 99 is newer"):
        frictionlab.load_run(copy)


def test_ctrl_c_during_the_write_is_held_until_the_file_is_complete(tmp_path, saved, monkeypatch):
    import signal

    run, _ = saved
    real = results._write

    def interrupted(f, run, compression):
        os.kill(os.getpid(), signal.SIGINT)  # the user hits Ctrl-C mid-write
        real(f, run, compression)

    monkeypatch.setattr(results, "_write", interrupted)
    with pytest.raises(KeyboardInterrupt):
        results.save_run(run, tmp_path / "r.h5")
    assert results.load_run(tmp_path / "r.h5").rows == run.rows  # complete, then interrupted
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.h5"]
    assert signal.getsignal(signal.SIGINT) is not None  # the previous handler is back
