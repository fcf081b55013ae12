"""Shared fixtures: the source and build folders (set by ctest, else derived from this file)."""

import os
import pathlib

import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("BATON_SOURCE_DIR",
                                         pathlib.Path(__file__).resolve().parents[2]))
BINARY_DIR = pathlib.Path(os.environ.get("BATON_BINARY_DIR", SOURCE_DIR / "build" / "release"))


@pytest.fixture(scope="session")
def panda():
    import baton
    return baton.model.RobotModel.panda()
