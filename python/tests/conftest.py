"""The package's tests: run from python/ of the source tree (PYTHONPATH=python) against the gisim
that GISIM names (ctest passes the build's), else the source tree's build/sim/gisim."""
import os
import sys

import pytest

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
import gisim  # noqa: E402


@pytest.fixture
def in_tmp(tmp_path, monkeypatch):
    """Runs the test in an empty folder: results/runs/NAME lands there."""
    monkeypatch.chdir(tmp_path)
    return tmp_path


@pytest.fixture
def tiny_worst_case():
    """A 2 x 2-cell worst-case sweep of 2 frames: about a second of wall time."""
    return {"name": "tiny_py", "platform": os.path.join(gisim.data_dir(), "platforms", "vm_alpha_calibrated.json"),
            "cycle": {"traffic": "worst_case", "variant": "blocking", "bounce_limit": 3, "frames": 2},
            "sweep": {"machines": [1, 2], "photons": [1000, 2000]}}
