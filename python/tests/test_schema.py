"""The CLI's and the Python JSON documents validate against docs/schema/*.schema.json.

Each test is skipped only when its schema file is not in the repository."""

import json

import pytest

import gough
from conftest import ROOT

SCHEMA_DIR = ROOT / "docs" / "schema"


def load_schema(name):
    path = SCHEMA_DIR / name
    if not path.exists():
        pytest.skip(f"{path.relative_to(ROOT)} is not in the repository")
    jsonschema = pytest.importorskip("jsonschema")
    schema = json.loads(path.read_text())
    cls = jsonschema.validators.validator_for(schema)
    cls.check_schema(schema)
    return cls(schema)


def test_paving_schema(cli):
    v = load_schema("paving.schema.json")
    for command, args, kwargs in [
        ("workspace", ["--eps", "16", "--include-outer"], dict(eps=16.0, include_outer=True)),
        ("singularity", ["--euler", "30,-40,30", "--eps", "16"], dict(orientation=gough.Orientation.euler(30, -40, 30), eps=16.0)),
    ]:
        cli_doc, _ = cli(command, *args)
        v.validate(cli_doc)
        v.validate(getattr(gough, command)(**kwargs).to_dict())


def test_msfs_schema(cli):
    v = load_schema("msfs.schema.json")
    region = "-300:300,-300:300,510:530"
    for args, kwargs in [
        ([], dict()),
        (["--region", region, "--method", "paper", "--eps", "8"], dict(region=region, method="paper", eps=8.0)),
    ]:
        cli_doc, _ = cli("msfs", *args)
        v.validate(cli_doc)
        v.validate(gough.msfs(**kwargs).to_dict())
