"""`frictionlab runs`: the results files under a folder as one table, filtered by the stored
scenario's values, sorted by a metric, read without their signals; unreadable files listed."""

import json

import h5py
import pytest

from frictionlab.store import index as index_module
from frictionlab.store.index import estimator_label, index
from tests.conftest import CONFIGS, invoke

SHORT = ["--set", "simulation.duration=2"]


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    root = tmp_path_factory.mktemp("index")
    for name, preset, extra in (
        ("a-full.h5", "full-state", []),
        ("b-pd.h5", "no-compensation", []),
        ("sub/c-kalman.h5", "paper", ["estimator=kalman", "noise.std=0.01"]),
        ("sub/d-adaptive.h5", "paper", ["estimator.gamma=1000", "estimator.k=100"]),
    ):
        result = invoke("run", CONFIGS / f"{preset}.yaml", *SHORT, *extra, "--out",
                        root / name, "-q")  # fmt: skip
        assert result.exit_code == 0, result.stderr
    assert invoke("estimate", CONFIGS / "signals" / "sine.yaml", "-e", "kalman", "--out",
                  root / "e.h5").exit_code == 0  # fmt: skip
    (root / "junk.h5").write_bytes(b"not HDF5")
    (root / "notes.txt").write_text("not listed")
    return root


def test_the_table_lists_every_results_file_and_says_what_else_is_there(folder):
    result = invoke("runs", folder)
    assert result.exit_code == 0, result.stderr
    lines = result.stdout.splitlines()
    assert lines[0].split()[:7] == [
        "file", "created", "scenario", "estimator", "noise", "[m]", "status"
    ]  # fmt: skip
    rows = {line.split()[0]: line for line in lines[2:6]}
    assert "  0.01 (seed 1)  " in rows["sub/c-kalman.h5"]  # noisy and noise-free tell apart
    assert "  0  " in rows["sub/d-adaptive.h5"]
    assert set(rows) == {"a-full.h5", "b-pd.h5", "sub/c-kalman.h5", "sub/d-adaptive.h5"}
    assert " adaptive:gamma=1000.0,k=100.0 " in rows["sub/d-adaptive.h5"]
    assert " no-compensation " in rows["b-pd.h5"] and " true " in rows["b-pd.h5"]
    assert lines[6] == f"4 results file(s) under {folder}/"
    assert lines[7] == "other frictionlab files: e.h5 (estimate)"
    assert lines[8].startswith("unreadable: junk.h5: unreadable results file")
    assert len(lines) == 9


def test_where_matches_the_stored_scenario_and_sort_orders_by_a_metric(folder):
    kalman = json.loads(invoke("runs", folder, "--where", "estimator.kind=kalman", "--json").stdout)
    assert [e["file"] for e in kalman if e["problem"] is None] == ["sub/c-kalman.h5"]
    noisy = index(folder, ["noise.std=0.01"])
    assert [e.file for e in noisy if e.problem is None] == ["sub/c-kalman.h5"]
    both = index(folder, ["plant.mass=10", "estimator.kind=true"])  # 10 matches 10.0
    assert sorted(e.file for e in both if e.problem is None) == ["a-full.h5", "b-pd.h5"]
    assert [e.file for e in index(folder, ["estimator.gamma=1000"]) if not e.problem] == [
        "sub/d-adaptive.h5"
    ]
    assert not [e for e in index(folder, ["status=diverged"]) if e.problem is None]
    ordered = [e for e in index(folder, sort="rms_error") if e.format == "frictionlab-run"]
    values = [e.metrics["rms_error"] for e in ordered if e.problem is None]
    assert values == sorted(values) and len(values) == 4
    steady = invoke("runs", folder, "--sort", "max_error")
    assert "max_error [m]" in steady.stdout.splitlines()[0]  # the sort key is shown


def test_json_entries_carry_the_attributes(folder):
    data = json.loads(invoke("runs", folder, "--json").stdout)
    by = {e["file"]: e for e in data}
    a = by["a-full.h5"]
    assert a["scenario"] == "full-state" and a["status"] == "ok" and a["diverged_at"] is None
    assert a["metrics"]["rms_velocity_error"] == 0 and a["created"].endswith("+00:00")
    assert by["junk.h5"]["status"] == "unreadable" and by["junk.h5"]["problem"]
    assert by["e.h5"]["format"] == "frictionlab-estimate"
    noise = by["sub/c-kalman.h5"]["noise"]
    assert (noise["std"], noise["seed"]) == (0.01, 1) and a["noise"]["std"] == 0


def test_no_signal_is_read(folder, monkeypatch):
    """Only attributes, shapes and the small axis of `weights` (its fuzzy centres) are read."""
    read = []
    original = h5py.Dataset.__getitem__

    def spy(self, key):
        if self.name.startswith("/signals/") and self.name != "/signals/basis":
            read.append(self.name)
        return original(self, key)

    monkeypatch.setattr(h5py.Dataset, "__getitem__", spy)
    assert len([e for e in index(folder) if e.problem is None]) == 5
    assert invoke("show", folder / "a-full.h5").exit_code == 0
    assert read == []


def test_bad_input_is_one_line(folder, tmp_path):
    for args, message in (
        ((tmp_path / "nope",), "no such folder"),
        ((folder / "a-full.h5",), "not a folder"),
        ((folder, "--sort", "speed"), "--sort speed: expected a metric"),
        ((folder, "--where", "estimator.kind"), "expected dotted.path=value"),
    ):
        result = invoke("runs", *args)
        assert result.exit_code == 2 and message in result.stderr, (args, result.stderr)
        assert result.stderr.count("\n") == 1


def test_estimator_labels_name_the_fields_off_the_defaults():
    kalman = index_module.estimator_defaults("kalman")
    assert estimator_label({**kalman, "process_noise": 12.5}) == "kalman:process_noise=12.5"
    defaults = index_module.estimator_defaults("levant")
    assert estimator_label({**defaults, "order": 2}) == "levant:order=2"
    assert estimator_label(defaults) == "levant"
    assert estimator_label({"kind": "not-registered", "x": 1}) == "not-registered:x=1"
