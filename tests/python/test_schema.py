"""`suspviz schema`: a JSON Schema that every shipped scenario, of either layout, meets, and
that a misspelt key fails, checked with the jsonschema package (Draft 2020-12)."""

import json
import subprocess
import tomllib

import jsonschema
import pytest

from conftest import ROOT, suspviz

SHIPPED = sorted((ROOT / "scenarios").glob("*.toml"))


@pytest.fixture(scope="module")
def validator():
    out = subprocess.run([suspviz(), "schema"], capture_output=True, text=True, check=True)
    schema = json.loads(out.stdout)
    jsonschema.Draft202012Validator.check_schema(schema)
    return jsonschema.Draft202012Validator(schema)


def test_both_layouts_are_in_the_schema(validator):
    defs = validator.schema["$defs"]
    assert len(validator.schema["anyOf"]) == 2
    assert {"name", "vehicle", "limits", "initial", "road", "run", "matching", "design", "map", "damage"} <= set(defs["RawScenario"]["properties"])
    assert {"vehicle", "axle", "seat", "design", "matching", "map"} <= set(defs["RawVehicleScenario"]["properties"])
    assert "wheelbase_m" in defs["RawTwoAxleVehicle"]["properties"]


@pytest.mark.parametrize("path", SHIPPED, ids=[p.name for p in SHIPPED])
def test_every_shipped_scenario_meets_the_schema(validator, path):
    doc = tomllib.loads(path.read_text())
    errors = [e.message for e in validator.iter_errors(doc)]
    assert not errors, f"{path.name}: {errors[:3]}"


@pytest.mark.parametrize("name", ["c_grade.toml", "truck_two_axle.toml"])
def test_a_misspelt_key_fails_the_schema(validator, name):
    doc = tomllib.loads((ROOT / "scenarios" / name).read_text())
    doc["run"]["dt"] = doc["run"].pop("dt_s")
    assert not validator.is_valid(doc), f"{name} with run.dt instead of run.dt_s passed"
