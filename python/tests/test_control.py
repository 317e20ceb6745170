"""The control jobs from Python give the command line's JSON, number for number."""
import json
import subprocess

import numpy as np
import pytest

import wmrid
from conftest import wmrid_bin


def cli_json(*args):
    out = subprocess.run([wmrid_bin(), *args, "--json"], check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


def test_read_run_log_gives_numpy_columns():
    log = wmrid.read_run_log("datasets/concic3/runs/LC_2_FF.csv")
    cols = log["columns"]
    assert isinstance(cols["t_s"], np.ndarray)
    assert len(cols["t_s"]) == len(cols["wheel_left_rad"]) > 100
    assert np.all(np.diff(cols["t_s"]) > 0)
    assert log["control_period_s"] == pytest.approx(0.1)
    assert "swing_rad" in cols and log["load_present"]


def test_score_equals_the_command_line():
    py = wmrid.score("datasets/concic3/runs/SL_2_PD.csv")
    cli = cli_json("score", "--log", "datasets/concic3/runs/SL_2_PD.csv")
    assert py == cli


def test_trajectory_equals_the_command_line():
    py = wmrid.trajectory("LC_2", params="datasets/concic3/nominal.yaml")
    cli = cli_json("trajectory", "LC_2", "--params", "datasets/concic3/nominal.yaml")
    for key in cli:
        assert py[key] == cli[key], key
    assert py["feasible"] is True
    assert py["table_csv"].startswith("# format: wmrid-desired-trajectory 1")


def test_compare_equals_the_command_line():
    args = dict(plant="datasets/concic3/truth.yaml", before="datasets/concic3/nominal.yaml",
                after="datasets/concic3/nominal.yaml", trajectories=["SL_2"], controllers=["PD", "FF"])
    py = wmrid.compare(**args)
    cli = cli_json("compare", "--plant", args["plant"], "--before", args["before"], "--after", args["after"],
                   "--trajectories", "SL_2", "--controllers", "PD,FF")
    assert py["results"] == cli["results"]
    assert "SL_2" in py["text"]


def test_simulate_returns_the_log(tmp_path):
    r = wmrid.simulate("datasets/concic3/truth.yaml", "datasets/concic3/runs/commands/swing_release.csv", seed=7)
    assert r["samples"] == len(r["log"]["columns"]["t_s"])
    assert np.isfinite(r["final"]["x_m"])


def test_a_bad_file_raises_input_error_naming_its_line(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("# format: wmrid-run-log 1\n# control_period_s: 0.1\n"
                   "t_s,wheel_left_rad,wheel_right_rad,dac_left_V,dac_right_V,current_left_A,current_right_A\n"
                   "0,0,0,0,0,0,0\n0.1,0,0,x,0,0,0\n0.2,0,0,0,0,0,0\n")
    with pytest.raises(wmrid.InputError) as e:
        wmrid.read_run_log(str(bad))
    assert str(bad) + ":5:" in str(e.value)
    assert isinstance(e.value, ValueError)


def test_an_unknown_preset_raises_value_error():
    with pytest.raises(ValueError, match="valid names"):
        wmrid.trajectory("NO_SUCH_PRESET")


def test_an_infeasible_run_raises_no_usable_result():
    with pytest.raises(wmrid.NoUsableResult, match="infeasible"):
        wmrid.run("datasets/concic3/truth.yaml", "PD", "datasets/concic3/nominal.yaml", "HLC_1")
