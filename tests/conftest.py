"""Shared fixtures: the LABMATE model loaded once, and pytester for the plugin tests."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import settings

from des_robot.core.loader import load_file
from des_robot.core.model import Model

# CI draws the property tests' examples from a fixed seed, so that a submission is judged on
# the same examples every time; a run on a developer's machine draws new ones each time and
# is where new counterexamples are found (then kept as deterministic tests).
settings.register_profile("ci", derandomize=True)
if os.environ.get("CI"):
    settings.load_profile("ci")

pytest_plugins = ["pytester"]

# the bad-input corpus is bad on purpose (files that exit, raise or do not parse at import):
# tests/test_cli_common.py runs it through the command line; pytest must not import it
collect_ignore = ["bad_inputs"]

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="session")
def labmate_module():
    return load_file(ROOT / "models" / "labmate.py")


@pytest.fixture(scope="session")
def labmate(labmate_module) -> Model:
    return labmate_module.model
