#!/usr/bin/env python3
"""Prints the crowd-and-channel table of docs/evaluation/gnss/crowd-sweep.md
from the accuracy.csv and positions.csv that `fleetmap gnss eval -o DIR`
wrote for each variant: the "all" row of loopy BP SLAM (K = 30, prior 0.5)
and its position error against the raw fixes.

  gnss_crowd_table.py LABEL=DIR [LABEL=DIR ...]
"""
import csv
import pathlib
import sys

SLAM = "loopy BP SLAM, K = 30, prior 0.5"


def row(label, directory):
    d = pathlib.Path(directory)
    with open(d / "accuracy.csv", newline="") as f:
        rows = [r for r in csv.DictReader(f) if r["run"] == SLAM and r["layer"] == "all"]
    if len(rows) != 1:
        sys.exit(f"{d / 'accuracy.csv'}: no single 'all' row of {SLAM!r}")
    a = rows[0]
    with open(d / "positions.csv", newline="") as f:
        positions = {r["positions"]: r for r in csv.DictReader(f)}
    raw = float(positions["raw fixes"]["mean_horizontal_error_m"])
    corrected = positions.get("corrected: " + SLAM)
    if corrected is None:
        sys.exit(f"{d / 'positions.csv'}: no row of {SLAM!r}")
    open_right = int(a["open_right"]) / int(a["open_observed"])
    occupied_right = int(a["occupied_right"]) / int(a["occupied_observed"])
    return (f"| {label} | {100 * open_right:.1f} % | {100 * occupied_right:.1f} % | "
            f"{float(a['auc']):.3f} | {raw:.2f} m | "
            f"{float(corrected['mean_horizontal_error_m']):.2f} m "
            f"({100 * float(corrected['reduction']):.1f} %) |")


def main():
    print("| scene | open right (≥ 95 %) | occupied right (≥ 80 %) | AUC | raw fixes | "
          "corrected (≥ 30 % less) |")
    print("|---|---:|---:|---:|---:|---:|")
    for arg in sys.argv[1:]:
        label, _, directory = arg.partition("=")
        print(row(label, directory))


if __name__ == "__main__":
    main()
