"""CITATION.cff (schema-checked by cffconvert in .ci/run) cites the version pyproject.toml
builds."""

import tomllib

import yaml
from conftest import ROOT


def test_the_citation_names_the_packages_version():
    cff = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert cff["version"] == project["version"]
    assert cff["license"] == "MIT" and (ROOT / "LICENSE").read_text().startswith("MIT License")
