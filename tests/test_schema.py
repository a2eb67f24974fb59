"""The JSON Schemas editors read: current, complete over the registries, and true to the presets."""

import json

import jsonschema
import pytest

from frictionlab.scenario.loading import load_yaml
from frictionlab.store import schema
from tests.conftest import CONFIGS

PRESETS = sorted(CONFIGS.glob("*.yaml"))
SIGNALS = sorted((CONFIGS / "signals").glob("*.yaml"))


def load(path):
    """As an editor's YAML 1.2 server reads it (1.0e6 is a number), which frictionlab does too."""
    return load_yaml(path.read_text(), str(path))


@pytest.fixture(scope="module")
def scenario_validator():
    return jsonschema.Draft202012Validator(schema.scenario_schema())


@pytest.mark.parametrize("which", sorted(schema.FILES))
def test_the_repository_copy_is_current(which):
    """configs/schema/ is what `frictionlab schema --out configs/schema` writes today."""
    committed = (CONFIGS / "schema" / schema.FILES[which]).read_text()
    assert committed == schema.text(which), "regenerate: frictionlab schema --out configs/schema"


@pytest.mark.parametrize("path", PRESETS + SIGNALS, ids=lambda p: p.name)
def test_every_preset_names_its_schema_and_validates(path, scenario_validator):
    first = path.read_text().splitlines()[0]
    which = "signal" if path.parent.name == "signals" else "scenario"
    assert (
        first
        == f"# yaml-language-server: $schema={'../' if which == 'signal' else ''}schema/{schema.FILES[which]}"
    )
    validator = (
        scenario_validator
        if which == "scenario"
        else jsonschema.Draft202012Validator(schema.signal_schema())
    )
    validator.validate(load(path))


def test_every_registered_kind_is_in_the_unions():
    from frictionlab.model.registry import CONTROLLERS, ESTIMATORS, REFERENCES

    text = json.dumps(schema.scenario_schema())
    for registry in (REFERENCES, ESTIMATORS, CONTROLLERS):
        for kind in registry:
            assert f'"const": "{kind}"' in text, kind


@pytest.mark.parametrize(
    "change",
    [
        {"plant": {"mass": -1}},  # a bound
        {"plant": {"masss": 10}},  # an unknown key
        {"estimator": {"kind": "kalman", "gamma": 3}},  # a key of another kind
        {"estimator": {"kind": "no-such-estimator"}},
        {"simulation": {"integrator": "rk5"}},
    ],
)
def test_the_schema_refuses_what_frictionlab_refuses(change, scenario_validator):
    data = load(CONFIGS / "paper.yaml")
    for section, values in change.items():
        data[section] = (
            {**(data.get(section) or {}), **values} if section != "estimator" else values
        )
    with pytest.raises(jsonschema.ValidationError):
        scenario_validator.validate(data)


@pytest.mark.parametrize(
    "section, path, says",
    [
        ({"kind": "kalman", "gamma": 3}, ["estimator"], "'gamma' was unexpected"),
        ({"k": 3, "gama": 1}, ["estimator"], "'gama' was unexpected"),  # the default kind
        ({"kind": "kalman", "process_noise": -1}, ["estimator", "process_noise"], "minimum"),
        ({"kind": "no-such-estimator"}, ["estimator", "kind"], "is not one of"),
    ],
)
def test_an_editor_is_told_the_bad_key_of_the_kind_written(section, path, says, scenario_validator):
    """The schema is discriminated on `kind`: the error an editor shows (jsonschema's best
    match, as yaml-language-server's) names the key of that kind, not the whole union."""
    data = load(CONFIGS / "paper.yaml")
    data["estimator"] = section
    error = jsonschema.exceptions.best_match(scenario_validator.iter_errors(data))
    assert error is not None and list(error.absolute_path) == path
    assert says in error.message and "any of the given schemas" not in error.message


def kind_section(section: dict, kind: str) -> dict:
    """The `then` of the branch of a kind-discriminated section for `kind`."""
    for branch in section["allOf"]:
        named = branch["if"]
        named = named.get("anyOf", [named])[0]
        if named["properties"]["kind"]["const"] == kind:
            return branch["then"]
    raise KeyError(kind)


def test_units_and_bounds_are_in_the_schema():
    section = schema.scenario_schema()["$defs"]["Plant"]["properties"]["friction"]
    for kind in ("lugre", "dahl", "elasto-plastic", "gms"):
        sigma0 = kind_section(section, kind)["properties"]["sigma0"]
        assert sigma0["exclusiveMinimum"] == 0 and "[N/m]" in sigma0["description"]
    assert set(section["properties"]["kind"]["enum"]) >= {"lugre", "stribeck", "karnopp"}
