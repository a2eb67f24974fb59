"""The command line: every bad input is one line on stderr and exit 2; results are never lost."""

import json
import os
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

import frictionlab
from frictionlab.model.registry import ALL
from tests.conftest import CONFIGS, ROOT, invoke, one_error_line

PAPER = str(CONFIGS / "paper.yaml")
SHORT = ["--set", "simulation.duration=2"]


@pytest.fixture
def bad_file(tmp_path):
    def write(text: str, name="bad.yaml") -> Path:
        path = tmp_path / name
        path.write_text(text)
        return path

    return write


def test_run_json_prints_one_object_and_saves(tmp_path):
    out = tmp_path / "r.h5"
    result = invoke("run", CONFIGS / "full-state.yaml", *SHORT, "--json", "--out", out)
    assert result.exit_code == 0, result.stderr
    summary = json.loads(result.stdout)
    assert set(summary) >= {"status", "diverged_at", "metrics", "output"}
    assert summary["status"] == "ok" and summary["diverged_at"] is None
    assert summary["output"] == str(out) and out.exists()


def test_diverged_run_is_a_result(tmp_path):
    out = tmp_path / "d.h5"
    result = invoke("run", PAPER, "--set", "simulation.duration=5", "--json", "--out", out)
    assert result.exit_code == 0
    summary = json.loads(result.stdout)
    assert summary["status"] == "diverged" and 0 < summary["diverged_at"] < 5
    with h5py.File(out) as f:
        assert f.attrs["status"] == "diverged"
        assert f["signals/position"].shape[0] == -(-f.attrs["samples"] // 10)
    failing = invoke(
        "run",
        PAPER,
        "--set",
        "simulation.duration=5",
        "--out",
        out,
        "--force",
        "--fail-on-divergence",
        "--quiet",
    )
    # --quiet: the results alone (the metrics), as compare and sweep print their tables alone
    assert failing.exit_code == 3 and failing.stdout.startswith("status: diverged")
    assert "saved" not in failing.stdout and "paper" not in failing.stdout


def test_a_divergence_time_prints_as_the_sample_time_does(tmp_path):
    """At Ts = 0.1 ms the paper's example diverges after sample k = 23629: t_k + Ts is
    2.3630000000000004 in float64 (what the file keeps, bit for bit), and 2.363 in JSON, as
    `run`, `show` and `runs` print it."""
    out = tmp_path / "d.h5"
    fast = ["simulation.sample_time=1e-4", "simulation.duration=3"]
    printed = json.loads(invoke("run", PAPER, *fast, "--json", "--out", out).stdout)
    with h5py.File(out) as f:
        stored = float(f.attrs["diverged_at"])
    assert stored == 23629 * 1e-4 + 1e-4 == 2.3630000000000004
    assert printed["diverged_at"] == 2.363
    assert json.loads(invoke("show", out, "--json").stdout)["diverged_at"] == 2.363
    (entry,) = json.loads(invoke("runs", tmp_path, "--json").stdout)
    assert entry["diverged_at"] == 2.363


def test_a_run_with_overrides_says_what_they_changed_not_the_stale_description(tmp_path):
    """paper.yaml says "published gains"; with other gains the run says what changed instead."""
    assert "published gains" in (CONFIGS / "paper.yaml").read_text()
    plain = invoke("run", PAPER, "simulation.duration=1", "--out", tmp_path / "a.h5")
    assert "published gains" not in plain.stdout.splitlines()[0]  # the duration was overridden
    tuned = invoke(
        "run",
        PAPER,
        "estimator.gamma=1000",
        "--set",
        "simulation.duration=1",
        "--out",
        tmp_path / "b.h5",
    )
    first = tuned.stdout.splitlines()[0]
    assert first == (
        "paper with overrides: estimator.gamma: 0.5 → 1000.0, simulation.duration: 300.0 → 1.0"
    )


def test_existing_results_are_never_overwritten_without_force(tmp_path):
    out = tmp_path / "keep.h5"
    assert (
        invoke("run", CONFIGS / "full-state.yaml", *SHORT, "--out", out, "--quiet").exit_code == 0
    )
    before = out.read_bytes()
    line = one_error_line(invoke("run", CONFIGS / "full-state.yaml", *SHORT, "--out", out))
    assert str(out) in line and "--force" in line
    assert out.read_bytes() == before
    assert (
        invoke(
            "run", CONFIGS / "full-state.yaml", *SHORT, "--out", out, "--force", "--quiet"
        ).exit_code
        == 0
    )
    assert out.read_bytes() != before


@pytest.mark.parametrize(
    "text, expected",
    [
        (
            "plant:\n  friction:\n    sigma0: -5\n",
            "bad.yaml:3: plant.friction.sigma0: must be > 0 (got -5)",
        ),
        ("plant:\n  mass: heavy\n", "bad.yaml:2: plant.mass: expected a number (got 'heavy')"),
        (
            "plant:\n  mas: 10\n",
            "bad.yaml:2: plant.mas: unknown key (expected one of: mass, friction, initial)",
        ),
        (
            "estimator:\n  kind: adaptiv\n",
            "bad.yaml:2: estimator.kind: unknown estimator 'adaptiv'; registered:",
        ),
        (
            "estimator:\n  kind: adaptive\n  tau: 1\n",
            "bad.yaml:3: estimator.tau: unknown key (expected one of: kind, k, gamma",
        ),
        (
            "simulation:\n  integrator: rk5\n",
            "bad.yaml:2: simulation.integrator: unknown integrator 'rk5'; registered: euler, heun, rk4",
        ),
        (
            "plant:\n  friction: {fc: 2.0, fs: 1.5}\n",
            "bad.yaml:2: plant.friction.fs: must be >= fc = 2.0 (got 1.5)",
        ),
        ("plant: [1, 2\n", "bad.yaml:2: not valid YAML"),
        ("- just\n- a list\n", "bad.yaml:1: expected a mapping of sections"),
        ("noise:\n  std: 0.1\nnoise:\n  std: 0.2\n", "bad.yaml:3: noise: duplicate key"),
        ("output:\n  every: 0\n", "bad.yaml:2: output.every: must be >= 1 (got 0)"),
    ],
)
def test_bad_scenarios_get_one_line(bad_file, text, expected, tmp_path):
    path = bad_file(text)
    for command in ("run", "validate"):
        line = one_error_line(invoke(command, path))
        assert expected in line, line
        assert line.startswith(f"error: {path}:")
    assert not list(tmp_path.glob("*.h5"))


def test_unknown_kind_suggests_the_closest(bad_file):
    line = one_error_line(invoke("validate", bad_file("estimator:\n  kind: finite-diference\n")))
    assert "did you mean 'finite-difference'?" in line
    for kind in ALL["estimator"]:
        assert kind in line


@pytest.mark.parametrize(
    "override, expected",
    [
        (
            "plant.friction.sigma0=-5",
            "plant.friction.sigma0=-5: plant.friction.sigma0: must be > 0 (got -5)",
        ),
        (
            "plant.friction.sigma9=3",
            "plant.friction.sigma9=3: plant.friction.sigma9: unknown key",
        ),
        ("estimator.gamma", "estimator.gamma: expected dotted.path=value"),
        ("noise.std.value=1", "noise.std.value=1: noise.std is not a section"),
        (
            "estimator.kind=kalmann",
            "estimator.kind=kalmann: estimator.kind: unknown estimator 'kalmann'",
        ),
        (
            "simulation.sample_time=fast",
            "simulation.sample_time=fast: simulation.sample_time: expected a number",
        ),
    ],
)
def test_bad_overrides_get_one_line(override, expected):
    line = one_error_line(invoke("validate", PAPER, "--set", override))
    assert expected in line, line


def test_bad_input_leaves_existing_results_untouched(tmp_path, bad_file):
    out = tmp_path / "keep.h5"
    assert (
        invoke("run", CONFIGS / "full-state.yaml", *SHORT, "--out", out, "--quiet").exit_code == 0
    )
    before = out.read_bytes()
    one_error_line(invoke("run", bad_file("plant:\n  mass: -1\n"), "--out", out, "--force"))
    one_error_line(invoke("run", PAPER, "--set", "noise.std=-1", "--out", out, "--force"))
    assert out.read_bytes() == before


def test_missing_and_unreadable_files(tmp_path):
    assert "no such scenario file" in one_error_line(invoke("run", tmp_path / "nope.yaml"))
    assert "no such results file" in one_error_line(invoke("show", tmp_path / "nope.h5"))
    junk = tmp_path / "junk.h5"
    junk.write_bytes(b"not hdf5 at all")
    assert "unreadable results file" in one_error_line(invoke("show", junk))
    other = tmp_path / "other.h5"
    with h5py.File(other, "w") as f:
        f["x"] = np.zeros(3)
    assert "not a frictionlab results file" in one_error_line(invoke("show", other))
    assert "is a directory" in one_error_line(invoke("show", tmp_path))


def test_unwritable_outputs_fail_before_simulating(tmp_path):
    a_file = tmp_path / "a_file"
    a_file.write_text("")
    line = one_error_line(invoke("run", PAPER, *SHORT, "--out", a_file / "x.h5"))
    assert line == f"error: {a_file / 'x.h5'}: cannot create the folder: {a_file} is a file"
    line = one_error_line(invoke("run", PAPER, *SHORT, "--out", tmp_path))
    assert "is a directory; give a file name" in line
    assert (
        invoke(
            "run", PAPER, *SHORT, "--quiet", "--out", tmp_path / "new" / "deep" / "r.h5"
        ).exit_code
        == 0
    )
    # a folder tree --out makes is said (a typo would make one); a name of another kind refused
    made = invoke("run", PAPER, *SHORT, "--out", tmp_path / "typo" / "r.h5")
    assert made.stderr.strip().splitlines()[-1] == f"note: created the folder {tmp_path / 'typo'}/"
    for command in (["run", PAPER, *SHORT], ["sweep", PAPER, "-g", "estimator.k=1", *SHORT]):
        line = one_error_line(invoke(*command, "--out", tmp_path / "r.txt"))
        assert "file is HDF5; give a name ending in .h5 (or .hdf5)" in line
    assert not (tmp_path / "r.txt").exists()


def test_show_reads_back_what_run_wrote(tmp_path):
    out = tmp_path / "r.h5"
    ran = json.loads(
        invoke("run", CONFIGS / "full-state.yaml", *SHORT, "--json", "--out", out).stdout
    )
    shown = json.loads(invoke("show", out, "--json").stdout)
    assert shown["metrics"] == ran["metrics"] and shown["status"] == "ok"
    assert shown["signals"]["weights"]["shape"] == [200, 5]
    text = invoke("show", out).stdout
    assert (
        "rms_error" in text and "estimator/" not in text.split("signals:")[1]
    )  # `true` has no internals


def test_list_shows_every_registry_entry_with_parameters():
    result = invoke("list")
    assert result.exit_code == 0
    for what, registry in ALL.items():
        assert f"{what}s:" in result.stdout
        for kind in registry:
            assert f"  {kind} " in result.stdout
    assert "gamma" in result.stdout and "[1/s²]" in result.stdout  # parameters with units


@pytest.mark.slow  # starts a process
def test_list_in_a_fresh_process_shows_every_family():
    """`frictionlab list` alone loads the block families (the registries fill on import)."""
    out = subprocess.run(
        [sys.executable, "-m", "frictionlab", "list"], capture_output=True, text=True, cwd=ROOT
    )
    assert out.returncode == 0, out.stderr
    for line in ("  sine ", "  point-to-point ", "  adaptive ", "  pd ", "  rk4 ", "  quantization ",
                 "  saturation ", "  step ", "file                   = (required)"):  # fmt: skip
        assert line in out.stdout, line


def test_validate_says_what_it_would_run():
    result = invoke("validate", PAPER, "--set", "estimator.gamma=1000")
    assert result.exit_code == 0 and "ok" in result.stdout and "300000 samples" in result.stdout


@pytest.mark.slow  # starts processes
def test_python_dash_m_and_console_script_agree(tmp_path):
    out = subprocess.run(
        [sys.executable, "-m", "frictionlab", "validate", PAPER],
        capture_output=True,
        text=True,
        env={**os.environ},
    )
    assert out.returncode == 0 and "ok" in out.stdout
    bad = subprocess.run(
        [sys.executable, "-m", "frictionlab", "run", str(tmp_path / "x.yaml")],
        capture_output=True,
        text=True,
    )
    assert bad.returncode == 2 and "Traceback" not in bad.stderr
    assert bad.stderr.strip() == f"error: {tmp_path / 'x.yaml'}: no such scenario file"


@pytest.mark.slow  # starts processes
@pytest.mark.parametrize(
    "args, expected",
    [
        (["run"], "error: frictionlab run: Missing argument 'SCENARIO'."),
        (["runn"], "error: frictionlab: No such command 'runn'. Did you mean 'run'"),
        (["run", PAPER, "--outt", "x.h5"], "error: frictionlab run: No such option: --outt"),
    ],
)
def test_usage_errors_are_one_line_too(tmp_path, args, expected):
    done = subprocess.run(
        [sys.executable, "-m", "frictionlab", *args],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=120,
    )
    assert done.returncode == 2
    assert done.stderr.strip().splitlines() == [done.stderr.strip()]
    assert done.stderr.startswith(expected), done.stderr


@pytest.mark.parametrize(
    "override, expected",
    [
        ("plant.mass=.inf", "plant.mass=.inf: plant.mass: must be a finite number (got inf)"),
        ("reference.amplitude=.nan", "reference.amplitude: must be a finite number (got nan)"),
        (
            "controller.fuzzy.centers=[.nan, 0]",
            "controller.fuzzy.centers.0: must be a finite number",
        ),
        ("simulation.duration=.inf", "simulation.duration: must be a finite number (got inf)"),
        ("simulation.duration=1.0e+7", "is 1e+10 samples, more than 100,000,000; check the units"),
        ("simulation.sample_time=1.0e-300", "samples, more than 100,000,000; check the units"),
        ("simulation.substeps=1000000000", "simulation.substeps: must be <= 10000"),
        ("output.every=99999999999999999999999", "output.every: must be <="),
        ("estimator.kind=[adaptive]", "estimator.kind: expected a name, one of: adaptive, "),
        (
            "controller.kind={a: 1}",
            "controller.kind: expected a name, one of: adaptive-lugre, force-drive, pd, spring-pull, velocity-drive (got {'a': 1})",
        ),
        ("estimator.kind=yes", "estimator.kind: unknown estimator 'yes'"),  # YAML 1.2: not `true`
        ("estimator={kind: high-gain, epsilon: 1.0e-200}", "estimator.epsilon: must be >= 1e-09"),
        ("foo.bar=1", "foo.bar=1: foo: unknown key"),  # the override, not the file, added it
        (
            "plant.mass=true",
            "plant.mass=true: plant.mass: expected a number (got True)",
        ),  # not 1 kg
    ],
)
def test_unphysical_values_and_kinds_are_one_line(override, expected):
    line = one_error_line(invoke("validate", PAPER, "--set", override))
    assert expected in line, line


def test_a_record_beyond_the_file_limit_is_refused_before_running():
    # 1e8 rows of 20 columns (14.9 GiB) stream to a file; 200 fuzzy sets more would be 164 GiB
    long = ["--set", "simulation.duration=1.0e+5", "--set", "output.every=1"]
    assert invoke("validate", PAPER, *long).exit_code == 0
    centers = "[" + ", ".join(f"{-1 + 2 * i / 199:.4f}" for i in range(200)) + "]"
    line = one_error_line(
        invoke("validate", PAPER, *long, "--set", f"controller.fuzzy.centers={centers}")
    )
    assert "output.every: 100,000,000 rows × 215 columns would record 160.2 GiB" in line
    assert "(at most 64 GiB before compression); keep fewer rows (output.every >= 3)" in line


def test_a_record_too_large_for_memory_is_refused_by_simulate(make_scenario):
    from frictionlab.base.errors import UserError

    sc = make_scenario("paper", "simulation.duration=1.0e+5", "output.every=1")
    with pytest.raises(UserError, match=r"record of 14\.9 GiB would not be held in memory"):
        frictionlab.simulate(sc)  # before anything is allocated or run


def test_yaml_aliases_are_refused(bad_file):
    # nested aliases expand exponentially ("billion laughs"); a self-reference recurses
    line = one_error_line(invoke("validate", bad_file("a: &a [1]\nb: &b [*a, *a]\nc: [*b, *b]\n")))
    assert line.endswith("bad.yaml:2: YAML aliases (*a) are not supported: write the value out")
    assert "YAML aliases" in one_error_line(invoke("validate", bad_file("plant: &p {mass: *p}\n")))


def test_json_has_no_infinity(tmp_path):
    result = invoke(
        "run",
        PAPER,
        "--set",
        "simulation.duration=0.01",
        "--set",
        "estimator={kind: levant, lipschitz: 1.0e+300}",
        "--out",
        tmp_path / "r.h5",
        "--json",
    )
    assert result.exit_code == 0, result.output
    assert "Infinity" not in result.stdout and "NaN" not in result.stdout
    json.loads(result.stdout)


@pytest.mark.parametrize(
    "args, expected",
    [
        (["--workers", "0"], "--workers must be >= 1 (got 0)"),
        (["--seeds", "100000000"], "--seeds must be <= 10,000"),
        (["--rerun-connect", ""], "--rerun-connect: give a viewer's URL"),
    ],
)
def test_compare_options_out_of_range(tmp_path, args, expected):
    line = one_error_line(
        invoke("compare", PAPER, "-e", "true", *SHORT, "--out", tmp_path / "c", *args)
    )
    assert expected in line, line
    assert not (tmp_path / "c").exists()


def test_the_same_variant_in_another_order_is_one_variant(tmp_path):
    line = one_error_line(
        invoke(
            "compare",
            PAPER,
            "-e",
            "adaptive:gamma=2,k=3",
            "-e",
            "adaptive:k=3,gamma=2",
            *SHORT,
            "--out",
            tmp_path / "c",
        )
    )
    assert "the same variant as --estimator adaptive:gamma=2,k=3" in line


def test_damaged_results_files_are_one_line(tmp_path):
    good = tmp_path / "good.h5"
    assert invoke("run", PAPER, *SHORT, "--out", good, "--quiet").exit_code == 0
    cases = {}
    for name, damage in {
        "signals-a-dataset": lambda f: (
            f.__delitem__("signals"),
            f.create_dataset("signals", data=[1]),
        ),
        "no-position-measured": lambda f: f["signals"].__delitem__("position_measured"),
        "short-velocity": lambda f: (
            f["signals"].__delitem__("velocity"),
            f["signals"].create_dataset("velocity", data=np.zeros(3)),
        ),
    }.items():
        path = tmp_path / f"{name}.h5"
        path.write_bytes(good.read_bytes())
        with h5py.File(path, "r+") as f:
            damage(f)
        cases[name] = path
    for name, path in cases.items():
        for command in (
            ["show", path],
            ["view", path, "--rrd", tmp_path / f"{name}.rrd"],
            ["estimate", path, "-e", "kalman", "--out", tmp_path / f"{name}-e.h5"],
        ):
            line = one_error_line(invoke(*command))
            assert line.startswith(f"error: {path}:"), (command, line)


def test_show_on_an_estimate_file_prints_its_record_and_table(tmp_path):
    """`show` needs no display for an estimate file: the record, each estimator's errors and lag
    (the numbers `estimate` printed), what made it; `--scenario` prints the signal spec."""
    out = tmp_path / "e.h5"
    made = invoke(
        "estimate", CONFIGS / "signals" / "sine.yaml", "-e", "kalman", "--out", out, "--json"
    )
    assert made.exit_code == 0
    table = json.loads(made.stdout)["table"]
    shown = invoke("show", out)
    assert shown.exit_code == 0, shown.stderr
    assert "sine.yaml (signal), 20000 samples at 0.001 s" in shown.stdout
    row = next(line for line in shown.stdout.splitlines() if line.startswith("kalman "))
    assert f"{table[0]['metrics']['rms_error']:.4g}" in row
    assert "made by: frictionlab" in shown.stdout
    as_json = json.loads(invoke("show", out, "--json").stdout)
    assert as_json["table"] == table and as_json["samples"] == 20000
    spec = invoke("show", out, "--scenario").stdout
    assert spec == (CONFIGS / "signals" / "sine.yaml").read_text()


@pytest.mark.parametrize(
    "text, expected",
    [
        ("\ufefftime,position\n0,0\n0.1,1\n0.2,2\n", None),  # a byte-order mark (Excel) is fine
        ("time,position\n0,0\n0.1,inf\n0.2,2\n", "position': not a finite number ('inf')"),
        ("time,position\n0,0\n0.1,1e400\n0.2,2\n", "not a finite number ('1e400')"),
        ("time,position\n-1e308,0\n1e308,1\n1.1e308,2\n", "log.csv: lines 2-3: time step inf s"),
        ("time,position\n-1e308,0\n1e308,1\n", "no time step is a finite number of seconds"),
    ],
)
def test_csv_edge_cases(tmp_path, text, expected):
    path = tmp_path / "log.csv"
    path.write_text(text, encoding="utf-8")
    result = invoke("estimate", path, "-e", "finite-difference", "--out", tmp_path / "e.h5")
    if expected is None:
        assert result.exit_code == 0, result.output
    else:  # a line per problem, then what to do
        assert result.exit_code == 2 and "Traceback" not in result.output
        assert expected in result.stderr.splitlines()[0], result.stderr


@pytest.mark.slow  # starts processes
def test_bare_frictionlab_prints_the_help_and_succeeds():
    done = subprocess.run(
        [sys.executable, "-m", "frictionlab"], capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0 and done.stderr == ""
    assert "Usage: frictionlab" in done.stdout and "compare" in done.stdout


@pytest.mark.slow  # starts processes
def test_help_versions_and_completion():
    import frictionlab

    assert invoke("-h").stdout == invoke("--help").stdout != ""
    short = invoke("run", "-h")
    assert short.exit_code == 0 and "--set PATH=VALUE" in short.stdout
    assert "<bool>" not in short.stdout and "<list[str]>" not in short.stdout
    assert "--skip SECONDS" in invoke("estimate", "-h").stdout
    assert invoke("--version").stdout.strip() == f"frictionlab {frictionlab.__version__}"
    done = subprocess.run(
        [sys.executable, "-m", "frictionlab", "--show-completion", "bash"],
        capture_output=True,
        text=True,
        timeout=120,
        env={**os.environ, "SHELL": "/bin/bash"},
    )
    assert done.returncode == 0 and "complete" in done.stdout and "frictionlab" in done.stdout


def test_overrides_as_hydra_writes_them(tmp_path):
    """Bare PATH=VALUE arguments after the scenario are overrides, as --set ones are."""
    bare = invoke(
        "run",
        CONFIGS / "full-state.yaml",
        "simulation.duration=2",
        "noise.std=0.001",
        "--json",
        "--out",
        tmp_path / "a.h5",
    )
    dashed = invoke(
        "run",
        CONFIGS / "full-state.yaml",
        "--set",
        "simulation.duration=2",
        "--set",
        "noise.std=0.001",
        "--json",
        "--out",
        tmp_path / "b.h5",
    )
    assert bare.exit_code == dashed.exit_code == 0, bare.stderr
    a, b = json.loads(bare.stdout), json.loads(dashed.stdout)
    assert a["samples"] == 2000 and a["metrics"] == b["metrics"]
    line = one_error_line(invoke("validate", PAPER, "estimator.gamma"))
    assert line == "error: estimator.gamma: expected dotted.path=value"


def test_validate_shows_what_the_overrides_changed():
    done = invoke("validate", PAPER, "estimator.gamma=1000", "--set", "estimator.k=10")
    assert done.exit_code == 0, done.stderr
    assert (
        "estimator.gamma: 0.5 → 1000.0" in done.stdout and "estimator.k: 1.0 → 10.0" in done.stdout
    )
    kalman = invoke("validate", PAPER, "estimator=kalman")
    assert "estimator.kind: adaptive → kalman" in kalman.stdout
    assert "estimator.gamma: 0.5 → —" in kalman.stdout  # the adaptive filter's keys are gone
    resolved = invoke("validate", PAPER, "estimator.gamma=1000", "--yaml")
    import yaml

    data = yaml.safe_load(resolved.stdout)
    assert data["estimator"]["gamma"] == 1000.0 and data["plant"]["mass"] == 10.0
