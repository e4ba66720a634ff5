"""Shared fixtures: a writable copy of the shipped configs, a CLI runner."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
CONFIGS = REPO / "configs"


def pytest_addoption(parser):
    parser.addoption("--regen-reference", action="store_true", default=False,
                     help="rewrite the regression references in tests/data (on purpose only)")


@pytest.fixture
def regen_reference(request) -> bool:
    return bool(request.config.getoption("--regen-reference"))


@pytest.fixture
def configs_copy(tmp_path: Path) -> Path:
    """A copy of configs/ in a temporary folder, safe to edit."""
    dst = tmp_path / "configs"
    shutil.copytree(CONFIGS, dst, ignore=shutil.ignore_patterns("*.py", "__pycache__"))
    return dst
