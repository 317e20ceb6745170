#!/usr/bin/env python3
"""Fit the shipped CONCIC III runs from Python and plot what the fit found.

The notebook-style walk through the library's entry points: calibrate the bench data, identify the
inertial, tire-friction and load parameters from the logged runs, then look at one run's logged
signals and the identified estimates against the nominal and the (synthetic) truth.

    make build
    PYTHONPATH=build/python /usr/bin/python3 examples/fit_shipped_runs.py [--out out/fit_shipped_runs.png]

Run it from the project root (the shipped data are named relative to it).
"""
import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import wmrid  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", default="datasets/concic3")
    ap.add_argument("--out", default="out/fit_shipped_runs.png")
    args = ap.parse_args()
    pathlib.Path(args.out).parent.mkdir(parents=True, exist_ok=True)

    # 1. Calibration: the amplifier lines, no-load curves and torque constants of the bench files.
    cal_file = args.out.rsplit(".", 1)[0] + "_calibration.yaml"
    cal = wmrid.calibrate_all(f"{args.data}/calibration", out=cal_file)
    for name, fit in cal["fits"].items():
        if name.endswith("torque_constant_Nm_per_A"):
            print(f"{name} = {fit['value']:.5f} +- {fit['std']:.5f}")

    # 2. Identification: one joint equation-error fit of every logged run.
    logs = sorted(str(p) for p in pathlib.Path(f"{args.data}/runs").glob("*.csv"))
    result = wmrid.identify(f"{args.data}/nominal.yaml", cal_file, logs)
    print(f"{'parameter':40s} {'nominal':>10s} {'identified':>12s} {'sigma':>10s}")
    for name, e in result["parameters"].items():
        if e.get("std") is not None and e["std"] > 0:
            print(f"{name:40s} {e['nominal']:10.5g} {e['value']:12.6g} {e['std']:10.2g}")
    for w in result.get("warnings", []):
        print("warning:", w["kind"] if isinstance(w, dict) else w)

    # 3. One run's logged signals, and the estimates relative to nominal.
    log = wmrid.read_run_log(f"{args.data}/runs/LC_2_FF.csv")
    c = log["columns"]
    dt = log["control_period_s"]
    fig, ax = plt.subplots(3, 1, figsize=(9, 9))
    for side in ("left", "right"):
        ax[0].plot(c["t_s"][1:], np.diff(c[f"wheel_{side}_rad"]) / dt, label=f"{side} wheel rate")
        ax[1].plot(c["t_s"], c[f"current_{side}_A"], label=f"{side} current")
    ax[0].set_ylabel("rad/s")
    ax[1].set_ylabel("A")
    for a in ax[:2]:
        a.legend()
        a.set_xlabel("t (s)")
    names = [n for n, e in result["parameters"].items() if e.get("std") and e["std"] > 0 and e["nominal"]]
    ratio = [result["parameters"][n]["value"] / result["parameters"][n]["nominal"] for n in names]
    err = [result["parameters"][n]["std"] / abs(result["parameters"][n]["nominal"]) for n in names]
    ax[2].errorbar(range(len(names)), ratio, yerr=err, fmt="o")
    ax[2].axhline(1.0, color="grey", lw=0.8)
    ax[2].set_xticks(range(len(names)))
    ax[2].set_xticklabels([n.split(".")[-1] for n in names], rotation=30, ha="right", fontsize=8)
    ax[2].set_ylabel("identified / nominal")
    fig.suptitle("LC_2_FF (synthetic log) and the joint fit of the shipped runs")
    fig.tight_layout()
    fig.savefig(args.out, dpi=100)
    print("wrote", args.out)


if __name__ == "__main__":
    main()
