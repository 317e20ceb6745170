"""Calibration and identification from Python: the command line's estimates, to 1e-12."""
import json
import pathlib
import subprocess

import pytest

import wmrid
from conftest import wmrid_bin

RUNS = sorted(str(p) for p in pathlib.Path("datasets/concic3/runs").glob("*.csv")) if pathlib.Path(
    "datasets/concic3/runs").is_dir() else []


@pytest.fixture(scope="module")
def calibration(tmp_path_factory):
    out = tmp_path_factory.mktemp("cal") / "cal.yaml"
    j = wmrid.calibrate_all("datasets/concic3/calibration", out=str(out))
    assert j["outputs"]["calibration"] == str(out)
    assert "drive.left.torque_constant_Nm_per_A" in j["fits"]
    return str(out)


def test_calibrate_all_equals_the_command_line(calibration):
    cli = json.loads(subprocess.run([wmrid_bin(), "calibrate", "all", "--dir", "datasets/concic3/calibration",
                                     "--json"], check=True, capture_output=True, text=True).stdout)
    py = wmrid.calibrate_all("datasets/concic3/calibration")
    assert py["fits"] == cli["fits"]


def test_identify_equals_the_command_line_to_1e_12(calibration, tmp_path):
    runs = [str(p) for p in sorted(pathlib.Path("datasets/concic3/runs").glob("*.csv"))]
    py = wmrid.identify("datasets/concic3/nominal.yaml", calibration, runs)
    cli = json.loads(subprocess.run([wmrid_bin(), "identify", "--params", "datasets/concic3/nominal.yaml",
                                     "--calibration", calibration, "--log-dir", "datasets/concic3/runs",
                                     "--out", str(tmp_path / "id.yaml"), "--json"],
                                    check=True, capture_output=True, text=True).stdout)
    assert py["parameters"].keys() == cli["parameters"].keys()
    estimated = 0
    for name, e in cli["parameters"].items():
        for key in ("value", "std"):
            a, b = py["parameters"][name][key], e[key]
            if a is None or b is None:
                assert a == b, (name, key)
            else:
                assert abs(a - b) <= 1e-12 * max(abs(a), abs(b)), (name, key, a, b)
        estimated += e.get("std") not in (None, 0)
    assert estimated >= 6
    assert py["not_identifiable"] == cli["not_identifiable"]


def test_a_bad_log_raises_with_its_line(calibration, tmp_path):
    bad = tmp_path / "bad.csv"
    text = pathlib.Path("datasets/concic3/runs/SL_2_PD.csv").read_text().splitlines()
    header = next(i for i, line in enumerate(text) if not line.startswith("#"))
    text[header + 3] = text[header + 3].replace(",", ",x", 1)
    bad.write_text("\n".join(text) + "\n")
    with pytest.raises(wmrid.InputError) as e:
        wmrid.identify("datasets/concic3/nominal.yaml", calibration, [str(bad)])
    assert f"{bad}:{header + 4}:" in str(e.value)


def test_the_same_log_twice_is_refused(calibration):
    with pytest.raises(wmrid.InputError, match="same"):
        wmrid.identify("datasets/concic3/nominal.yaml", calibration,
                       ["datasets/concic3/runs/SL_2_PD.csv", "datasets/concic3/runs/SL_2_PD.csv"])
