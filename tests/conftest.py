from __future__ import annotations

import shutil

import pytest


def pytest_addoption(parser):
    parser.addoption("--waves", action="store_true", default=False,
                     help="tests/hdl/test_benches.py: dump each bench run's waves to "
                          "build/waves/<run id>.fst (default: no waves)")


def pytest_collection_modifyitems(config, items):
    """Simulator tests need GHDL; without it they are skipped with the reason."""
    if shutil.which("ghdl"):
        return
    skip = pytest.mark.skip(reason="GHDL not found (run `make setup` as root, or apt-get install ghdl)")
    for item in items:
        if "simulator_required" in item.keywords:
            item.add_marker(skip)
