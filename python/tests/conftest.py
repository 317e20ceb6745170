import os
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(autouse=True)
def _run_from_the_project_root(monkeypatch):
    # The shipped data are named relative to the project root, as on the command line.
    monkeypatch.chdir(ROOT)


def wmrid_bin():
    return os.environ.get("WMRID_BIN", str(ROOT / "build" / "apps" / "wmrid"))
