#!/usr/bin/env python3
"""Prints the crowd-and-channel table of docs/evaluation/gnss/crowd-sweep.md
from the accuracy.csv and positions.csv that `fleetmap gnss eval -o DIR`
wrote for each variant: the "all" rows of loopy BP SLAM (K = 30, any prior)
and of the same alternating with shadow matching (patent method 2200, one
turn; with --smoother, shadow matching and smoothing), and their position
errors against the raw fixes; the open cells' rate is also split into those
above an obstacle (a truly occupied cell below them) and the others, and
into those in line of sight of a receiver (a true signal path crossed them
before any obstacle) and the rest. A mapper a directory has no run of is left
out; a LABEL given twice (two directories of one scene) prints each mapper
once.

  gnss_crowd_table.py LABEL=DIR [LABEL=DIR ...]
"""
import csv
import pathlib
import sys

# The runs by name: "loopy BP SLAM, K = 30, prior P" and the same with a
# suffix, where P is the prior as `fleetmap gnss eval` words it ("0.5", or
# with --prior-top and --coupling "0.5 at the ground falling to 0.48 at the
# top, neighbours coupled with J = 0.3").
SLAM = "loopy BP SLAM, K = 30, prior "
ALTERNATING = ", alternating with shadow matching (method 2200), 1 turn"
SMOOTHED = ", alternating with shadow matching and smoothing (method 2200), 1 turn"
MAPPERS = [("SLAM", ""), ("SLAM + shadow matching, 1 turn", ALTERNATING),
           ("SLAM + shadow matching and smoothing, 1 turn", SMOOTHED)]


def is_run(name, suffix):
    """Whether NAME is loopy BP SLAM with K = 30 and SUFFIX (none: plain SLAM)."""
    if not name.startswith(SLAM):
        return False
    if suffix:
        return name.endswith(suffix)
    return "alternating" not in name


def open_split(a, prefix):
    """'x % of n / y % of m': the open cells counted under PREFIX_observed and
    PREFIX_right, and the other open cells; '–' where the CSV has no such
    column."""
    if not a.get(prefix + "_observed"):
        return "–"
    part_n = int(a[prefix + "_observed"])
    part_right = int(a[prefix + "_right"])
    rest_n = int(a["open_observed"]) - part_n
    rest_right = int(a["open_right"]) - part_right
    return (f"{100 * part_right / max(part_n, 1):.1f} % of {part_n} / "
            f"{100 * rest_right / max(rest_n, 1):.1f} % of {rest_n}")


def row(label, mapper, suffix, directory):
    d = pathlib.Path(directory)
    with open(d / "accuracy.csv", newline="") as f:
        rows = [r for r in csv.DictReader(f) if is_run(r["run"], suffix) and r["layer"] == "all"]
    if not rows:
        return None
    if len(rows) != 1:
        sys.exit(f"{d / 'accuracy.csv'}: no single 'all' row of {mapper!r}")
    a = rows[0]
    run = a["run"]
    with open(d / "positions.csv", newline="") as f:
        positions = {r["positions"]: r for r in csv.DictReader(f)}
    raw = float(positions["raw fixes"]["mean_horizontal_error_m"])
    corrected = positions.get("corrected: " + run)
    if corrected is None:
        sys.exit(f"{d / 'positions.csv'}: no row of {run!r}")
    open_right = int(a["open_right"]) / int(a["open_observed"])
    occupied_right = int(a["occupied_right"]) / int(a["occupied_observed"])
    # Open cells above an obstacle and the others (columns since 2026-12-17),
    # and in line of sight of a receiver and the rest (since that evening).
    split = open_split(a, "open_above_obstacle")
    sight = open_split(a, "open_in_sight")
    return (f"| {label} | {mapper} | {100 * open_right:.1f} % | {split} | {sight} | "
            f"{100 * occupied_right:.1f} % | "
            f"{float(a['auc']):.3f} | {raw:.2f} m | "
            f"{float(corrected['mean_horizontal_error_m']):.2f} m "
            f"({100 * float(corrected['reduction']):.1f} %) |")


def main():
    print("| scene | mapper | open right (≥ 95 %) | open right: above obstacles / elsewhere "
          "| open right: in line of sight / reached only through an obstacle "
          "| occupied right (≥ 80 %) | AUC | raw fixes | corrected (≥ 30 % less) |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|")
    printed = set()
    for arg in sys.argv[1:]:
        label, _, directory = arg.partition("=")
        found = False
        for mapper, suffix in MAPPERS:
            line = row(label, mapper, suffix, directory)
            found = found or line is not None
            if line is not None and (label, mapper) not in printed:
                printed.add((label, mapper))
                print(line)
        if not found:
            sys.exit(f"{directory}: none of the mappers' runs")


if __name__ == "__main__":
    main()
