"""`frictionlab identify` (frictionlab.studies.identify): the 1995 set recovered from its own
simulated experiments (configs/identify/) noise-free and with a 1 µm encoder within the stated
tolerances, the curve's fit and its bootstrap on synthetic segments, the spread of re-simulated
trials against the Jacobian's under force noise, and the command (CSV in, plant section out, bad
input in one line)."""

import math

import numpy as np
import pytest
import yaml

from frictionlab.loop.simulate import simulate
from frictionlab.scenario.loading import validate
from frictionlab.store.force_records import record_of, with_force_noise, write_force_record
from frictionlab.store.scenarios import load_scenario
from frictionlab.studies.identify import ORDER, identify, plant_section
from frictionlab.studies.identify.curve import fit_curve, resample, steady_force
from frictionlab.studies.identify.segments import Segment, find_segments
from tests.conftest import CONFIGS, invoke, one_error_line

TRUE = {"sigma0": 1e5, "sigma1": math.sqrt(1e5), "sigma2": 0.4, "fc": 1.0, "fs": 1.5, "vs": 1e-3}
SPEEDS = (
    0.1,
    0.2,
    0.4,
    0.7,
    1,
    1.4,
    2,
    3,
    5,
    10,
    30,
    100,
    300,
)  # mm/s, configs/identify/velocity-steps.yaml
ENCODER = "sensor.quantization.resolution=1e-6"


@pytest.fixture(scope="module")
def records():
    """(steps, chirp) records of the identification presets, noise-free and with the encoder."""
    out = {}
    for case, extra in (("free", []), ("encoder", [ENCODER])):
        out[case] = tuple(
            record_of(simulate(load_scenario(CONFIGS / "identify" / f"{name}.yaml", extra)))
            for name in ("velocity-steps", "presliding-chirp")
        )
    return out


def relative_errors(result):
    return {k: result.values[k] / TRUE[k] - 1 for k in ORDER}


def test_segments_are_the_programmed_speeds(records):
    found = find_segments(records["free"][0])
    speeds = sorted(abs(s.velocity) for s in found)
    assert speeds == pytest.approx([1e-3 * v for v in SPEEDS], rel=1e-9)
    signs = [math.copysign(1, s.velocity) for s in found]
    assert signs == [(-1) ** i for i in range(len(SPEEDS))]  # alternating, as programmed


def test_noise_free_recovery(records):
    """The issue's bound is 1 %; the fit gets the set to about 1e-9."""
    result = identify(*records["free"], trials=0)
    assert result.mass == 1.0  # from the results' scenario
    errors = relative_errors(result)
    assert max(abs(e) for e in errors.values()) < 1e-6, errors


def test_recovery_with_a_1_micrometre_encoder(records):
    """Stated tolerance: 0.1 % for every parameter (measured: σ0 worst, about 6e-4)."""
    result = identify(*records["encoder"], trials=0)
    errors = relative_errors(result)
    assert max(abs(e) for e in errors.values()) < 1e-3, errors


def test_force_noise_the_jacobian_understates_sigma0_and_the_trials_do_not(records):
    """0.01 N of noise on both recorded forces: still within 1 %; the output-error residuals are
    correlated, and the re-simulated trials' std of σ0 is several times the Jacobian's."""
    steps, chirp = records["free"]
    result = identify(with_force_noise(steps, 0.01, 2), with_force_noise(chirp, 0.01, 3), trials=5)
    errors = relative_errors(result)
    assert max(abs(e) for e in errors.values()) < 0.01, errors
    pre = result.presliding
    assert pre.refits == 5 and "re-simulated" in pre.method
    assert pre.spread["sigma0"] > 2 * pre.jacobian_std["sigma0"], (pre.spread, pre.jacobian_std)
    low, high = pre.interval["sigma0"]
    assert low < pre.values["sigma0"] < high


def test_curve_fit_and_its_bootstrap_on_synthetic_segments():
    """Segments on the exact curve are fitted exactly; with independent Gaussian errors of σ on
    each F_j, the Jacobian std and the residual bootstrap's agree with the spread of repeated
    fits (independent errors: the Jacobian is honest here)."""
    v = np.array([s * 1e-3 * sign for s in SPEEDS for sign in (1, -1)])
    exact = steady_force(TRUE, v)
    fitted = fit_curve([Segment(x, f, 0, 1, 1) for x, f in zip(v, exact, strict=True)])
    for k in ("fc", "fs", "vs", "sigma2"):
        assert fitted.values[k] == pytest.approx(TRUE[k], rel=1e-9)
    rng = np.random.default_rng(7)
    sigma = 2e-3
    fits = []
    for _ in range(60):
        noisy = exact + sigma * rng.standard_normal(v.size)
        fits.append(fit_curve([Segment(x, f, 0, 1, 1) for x, f in zip(v, noisy, strict=True)]))
    spread = np.std([f.values["fs"] for f in fits], ddof=1)
    one = fits[0]
    assert one.jacobian_std["fs"] == pytest.approx(spread, rel=0.35)
    noisy = exact + sigma * np.random.default_rng(8).standard_normal(v.size)
    segs = [Segment(x, f, 0, 1, 1) for x, f in zip(v, noisy, strict=True)]
    boot = resample(segs, fit_curve(segs), 60, seed=1)
    assert boot.spread["fs"] == pytest.approx(spread, rel=0.5)


def test_identify_command_writes_a_plant_section(records, tmp_path):
    steps, chirp = tmp_path / "steps.csv", tmp_path / "chirp.csv"
    write_force_record(steps, records["free"][0])
    write_force_record(chirp, records["free"][1])
    out = tmp_path / "plant.yaml"
    result = invoke("identify", steps, chirp, "--mass", "1", "--trials", "0", "--out", out)
    assert result.exit_code == 0, result.stderr
    assert "13 constant-velocity segments" in result.stdout and f"saved {out}" in result.stdout
    data = yaml.safe_load(out.read_text())
    assert data["plant"]["friction"]["kind"] == "lugre"
    for k in ORDER:
        assert data["plant"]["friction"][k] == pytest.approx(TRUE[k], rel=1e-6)
    sc = validate({"plant": data["plant"]}, str(out))  # a valid plant section
    assert sc.plant.friction.sigma0 == pytest.approx(1e5, rel=1e-6)
    again = invoke("identify", steps, chirp, "--mass", "1", "--trials", "0", "--out", out)
    assert "exists" in one_error_line(again)  # no silent overwrite without --force
    curve_only = invoke("identify", steps, "--trials", "0", "--json")
    assert curve_only.exit_code == 0, curve_only.stderr
    assert '"kind": "stribeck"' in curve_only.stdout


def test_identify_bad_input_is_one_line(records, tmp_path):
    chirp = tmp_path / "chirp.csv"
    write_force_record(chirp, records["free"][1])
    line = one_error_line(invoke("identify", tmp_path / "missing.csv"))
    assert "missing.csv" in line
    wrong = tmp_path / "wrong.csv"
    wrong.write_text("time,force,pos\n0,0,0\n1,0,0\n2,0,0\n")
    assert "no column 'position'" in one_error_line(invoke("identify", wrong))
    # a chirp has no constant-velocity segment: the curve cannot be fitted
    assert "constant-velocity segment" in one_error_line(invoke("identify", chirp, "--trials", "0"))
    # a CSV does not say the mass: the presliding fit needs it
    steps = tmp_path / "steps.csv"
    write_force_record(steps, records["free"][0])
    assert "--mass" in one_error_line(invoke("identify", steps, chirp, "--trials", "0"))


def test_plant_section_of_a_curve_alone_is_the_static_model(records):
    result = identify(records["free"][0], trials=0)
    section = plant_section(result)
    assert section["friction"]["kind"] == "stribeck" and "sigma0" not in section["friction"]
    validate({"plant": section, "controller": {"kind": "pd"}}, "identified")
