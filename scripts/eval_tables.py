"""Reading what `fleetmap eval -o DIR` writes, for the study scripts
(noise_study.py, fleet_study.py, slam_options_study.py, seed_spread.py,
run-eval-ideas.sh), and writing their files atomically (also for
splice_tables.py). Only the Python standard library.

table_4_1.csv carries the thesis' own row beside ours (thesis_successful,
thesis_total; empty where the thesis has none), so no script repeats the
thesis' numbers.
"""

import csv
import os
import sys


def percent(successful, total):
    """successful of total in percent; 0 for no total."""
    return 100.0 * successful / total if total else 0.0


def write_atomically(path, text, program):
    """Writes TEXT to PATH through a temporary file beside it and a rename,
    so that PATH holds the old text or the new, never part of it; exits
    naming the file when it cannot be written."""
    tmp = f"{path}.tmp"
    try:
        with open(tmp, "w") as f:
            f.write(text)
        os.replace(tmp, path)
    except OSError as e:
        sys.exit(f"{program}: {path}: {e.strerror}")


def read_csv(directory, name, program):
    """The rows of DIR/NAME as dicts; exits naming the file if it cannot be read."""
    path = os.path.join(directory, name)
    try:
        with open(path, newline="") as f:
            return list(csv.DictReader(f))
    except OSError as e:
        sys.exit(f"{program}: {path}: {e.strerror}")


def thesis_rows(directory, program, hex_side="1"):
    """{method: (successful, total)} of the thesis' check-stage rows at the
    hexagon side, from DIR/table_4_1.csv; exits naming the file and the
    field if a row lacks them."""
    path = os.path.join(directory, "table_4_1.csv")
    out = {}
    for row in read_csv(directory, "table_4_1.csv", program):
        if row["check_stage"] != "true" or row["hex_side_m"] != hex_side:
            continue
        for field in ("thesis_successful", "thesis_total"):
            value = row.get(field)
            if value is None:
                sys.exit(f"{program}: {path}: no column {field} (made by an older fleetmap eval?)")
            if value and not value.isdigit():
                sys.exit(f"{program}: {path}: {row['method']}: {field} {value!r} is not a count")
        if row["thesis_successful"] and row["thesis_total"]:
            out[row["method"]] = (int(row["thesis_successful"]), int(row["thesis_total"]))
    return out


def placed_wrong(directory, program):
    """How many distinct wrong merges of the check-stage rows at 1 m in
    DIR/wrong_merges.md are placed wrong: turned more than 10 degrees or
    moving a transmitter more than 2 m (the rest are placed right and fail
    4.2 on an association). Exits naming the file and the row when a row's
    rotation error or displacement is not a number."""
    path = os.path.join(directory, "wrong_merges.md")
    try:
        with open(path) as f:
            lines = f.read().splitlines()
    except OSError as e:
        sys.exit(f"{program}: {path}: {e.strerror}")
    count = 0
    seen = set()
    for line in lines:
        f = [c.strip() for c in line.split("|")]
        if len(f) < 9 or "Check stage" not in f[1] or f[2] != "1 m" or line in seen:
            continue
        seen.add(line)
        try:
            turned, moved = float(f[6].rstrip("°")), float(f[7].rstrip(" m"))
        except ValueError:
            sys.exit(f"{program}: {path}: row {line!r}: rotation error or displacement "
                     "is not a number")
        count += turned > 10 or moved > 2
    return count
