#!/usr/bin/env python3
"""Prints the crowd-and-channel table of docs/evaluation/gnss/crowd-sweep.md
from the accuracy.csv and positions.csv that `fleetmap gnss eval -o DIR`
wrote for each variant: the "all" rows of loopy BP SLAM (K = 30, prior 0.5)
and of the same alternating with shadow matching (patent method 2200, one
turn; with --smoother, shadow matching and smoothing), and their position
errors against the raw fixes; the open cells' rate is also split into those
above an obstacle (a truly occupied cell below them) and the others. A mapper a directory has no run of is left
out; a LABEL given twice (two directories of one scene) prints each mapper
once.

  gnss_crowd_table.py LABEL=DIR [LABEL=DIR ...]
"""
import csv
import pathlib
import sys

SLAM = "loopy BP SLAM, K = 30, prior 0.5"
ALTERNATING = SLAM + ", alternating with shadow matching (method 2200), 1 turn"
SMOOTHED = SLAM + ", alternating with shadow matching and smoothing (method 2200), 1 turn"
MAPPERS = [("SLAM", SLAM), ("SLAM + shadow matching, 1 turn", ALTERNATING),
           ("SLAM + shadow matching and smoothing, 1 turn", SMOOTHED)]


def row(label, mapper, run, directory):
    d = pathlib.Path(directory)
    with open(d / "accuracy.csv", newline="") as f:
        rows = [r for r in csv.DictReader(f) if r["run"] == run and r["layer"] == "all"]
    if not rows:
        return None
    if len(rows) != 1:
        sys.exit(f"{d / 'accuracy.csv'}: no single 'all' row of {run!r}")
    a = rows[0]
    with open(d / "positions.csv", newline="") as f:
        positions = {r["positions"]: r for r in csv.DictReader(f)}
    raw = float(positions["raw fixes"]["mean_horizontal_error_m"])
    corrected = positions.get("corrected: " + run)
    if corrected is None:
        sys.exit(f"{d / 'positions.csv'}: no row of {run!r}")
    open_right = int(a["open_right"]) / int(a["open_observed"])
    occupied_right = int(a["occupied_right"]) / int(a["occupied_observed"])
    # Open cells above an obstacle and the others (columns since 2026-12-17).
    split = "–"
    if a.get("open_above_obstacle_observed"):
        above_n = int(a["open_above_obstacle_observed"])
        above_right = int(a["open_above_obstacle_right"])
        other_n = int(a["open_observed"]) - above_n
        other_right = int(a["open_right"]) - above_right
        split = (f"{100 * above_right / max(above_n, 1):.1f} % of {above_n} / "
                 f"{100 * other_right / max(other_n, 1):.1f} % of {other_n}")
    return (f"| {label} | {mapper} | {100 * open_right:.1f} % | {split} | "
            f"{100 * occupied_right:.1f} % | "
            f"{float(a['auc']):.3f} | {raw:.2f} m | "
            f"{float(corrected['mean_horizontal_error_m']):.2f} m "
            f"({100 * float(corrected['reduction']):.1f} %) |")


def main():
    print("| scene | mapper | open right (≥ 95 %) | open right: above obstacles / elsewhere "
          "| occupied right (≥ 80 %) | AUC | raw fixes | corrected (≥ 30 % less) |")
    print("|---|---|---:|---:|---:|---:|---:|---:|")
    printed = set()
    for arg in sys.argv[1:]:
        label, _, directory = arg.partition("=")
        found = False
        for mapper, run in MAPPERS:
            line = row(label, mapper, run, directory)
            found = found or line is not None
            if line is not None and (label, mapper) not in printed:
                printed.add((label, mapper))
                print(line)
        if not found:
            sys.exit(f"{directory}: none of the mappers' runs")


if __name__ == "__main__":
    main()
