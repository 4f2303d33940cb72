#!/usr/bin/env python3
"""How the check-stage rows of thesis Table 4.1 depend on the sensors' noise.

Reads `fleetmap eval -o DIR` directories (table_4_1.csv, evidence_bound.csv,
maps.csv) named on the command line as SCENE:FACTOR:CONFIG:SEED=DIR, where
FACTOR scales every sensor noise of the simulator (TOA, AOA, IMU speed and
heading; the filter keeps its own defaults) and CONFIG names the matching
options. Prints Markdown: per scene, the SLAM maps' errors per factor, and
per configuration the check-stage rows summed over the seeds (success rate,
wrong merges accepted) beside the thesis' row, with the evidence bound and
the successes that combined the maps.

  python3 scripts/noise_study.py room:1:defaults:1=/tmp/a room:0.5:defaults:1=/tmp/b ...
"""

import os
import sys
from collections import defaultdict

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import eval_tables  # noqa: E402

PROGRAM = "noise_study.py"


# What the configuration names of scripts/run-noise-study.sh stand for.
CONFIG_NAMES = {
    "defaults": "The thesis' options (no --config)",
    "separated-clear": ("The merger's options until 2026-12-24 "
                        "(config/matching-separated-clear.txtpb)"),
    "regularized": "The merger's options (config/matching-regularized.txtpb)",
}


def noise_factor(text):
    try:
        return float(text)
    except ValueError:
        raise ValueError("is not a number") from None


def parse_args(argv, variant=noise_factor, name="factor", program=PROGRAM, scene="scene"):
    """(scene, variant, config, seed, directory) per SCENE:FACTOR:CONFIG:SEED=DIR
    argument. variant converts the second field, called name (the noise
    factor here), and raises ValueError with what is wrong with it; scene
    names the first field in messages."""
    runs = []
    form = f"{scene.upper()}:{name.upper()}:CONFIG:SEED=DIR"
    for arg in argv:
        parts = arg.split("=", 1)[0].split(":")
        if "=" not in arg or len(parts) != 4:
            sys.exit(f"{program}: argument {arg!r}: expected {form}")
        directory = arg.split("=", 1)[1]
        scene, field, config, seed = parts
        try:
            value = variant(field)
        except ValueError as e:
            sys.exit(f"{program}: argument {arg!r}: {name} {field!r} {e}")
        runs.append((scene, value, config, seed, directory))
    return runs


def read_csv(directory, name):
    return eval_tables.read_csv(directory, name, PROGRAM)


percent = eval_tables.percent


def factor_label(factor):
    return f"x{factor:g}"


def summarize(runs):
    # rows[scene][config][method][factor] = [successful, total, wrong, bound, merged right]
    rows = defaultdict(lambda: defaultdict(lambda: defaultdict(dict)))
    # maps[scene][factor] = [sum of per-map mean errors, maps, reliable off, reliable]
    maps = defaultdict(dict)
    seeds = defaultdict(set)
    seen_maps = set()
    # thesis[scene] = {method: (successful, total)}: empty for a scene that is
    # not the thesis' room (fleetmap eval then writes no thesis row).
    thesis = defaultdict(dict)
    for scene, factor, config, seed, directory in runs:
        seeds[scene].add(seed)
        thesis[scene].update(eval_tables.thesis_rows(directory, PROGRAM))
        bounds = {
            r["method"]: int(r["evidence_bound"])
            for r in read_csv(directory, "evidence_bound.csv")
            if r["hex_side_m"] == "1"
        }
        for r in read_csv(directory, "table_4_1.csv"):
            if r["check_stage"] != "true":
                continue
            if "merged_right" not in r:
                sys.exit(f"{PROGRAM}: {os.path.join(directory, 'table_4_1.csv')}: no column "
                         "merged_right (made by an older fleetmap eval?)")
            cell = rows[scene][config][r["method"]].setdefault(factor, [0, 0, 0, 0, 0])
            cell[0] += int(r["successful"])
            cell[1] += int(r["total"])
            cell[2] += int(r["wrong_merges"])
            cell[3] += bounds.get(r["method"], 0)
            cell[4] += int(r["merged_right"])
        # The maps depend on scene, factor and seed only: count them once.
        if (scene, factor, seed) in seen_maps:
            continue
        seen_maps.add((scene, factor, seed))
        m = maps[scene].setdefault(factor, [0.0, 0, 0, 0])
        for r in read_csv(directory, "maps.csv"):
            if int(r["reliable"]) == 0:
                continue
            m[0] += float(r["mean_error_m"])
            m[1] += 1
            m[2] += int(r["off"])
            m[3] += int(r["reliable"])
    return rows, maps, seeds, thesis


def main():
    runs = parse_args(sys.argv[1:])
    if not runs:
        sys.exit(__doc__)
    rows, maps, seeds, thesis = summarize(runs)
    print("# The check stage against the sensors' noise\n")
    print(
        "Made by `scripts/run-noise-study.sh` (`fleetmap eval --noise-scale FACTOR`: "
        "the simulator's TOA, AOA, IMU speed and heading noise, each its default times "
        "the factor; the filter keeps assuming the defaults). Rows: thesis Table 4.1's check-stage rows at "
        "1 m, successful of total summed over the seeds, the wrong merges accepted in "
        "brackets, the evidence bound (docs/evaluation.md) after the slash, and after "
        "the second the successes that combined the maps (\"Merged right\"; the others "
        "rejected a pair the plain method got wrong).\n"
    )
    for scene in sorted(rows):
        factors = sorted(maps[scene], reverse=True)
        print(f"## {scene} (seeds {', '.join(sorted(seeds[scene], key=int))})\n")
        print_tables(maps[scene], rows[scene], thesis[scene], factors, factor_label)


def print_tables(maps, rows, thesis, columns, label, extra=None):
    """One scene's tables: the SLAM maps' errors and, per configuration, the
    check-stage rows beside the thesis', one column per key of columns
    (headed label(key)). maps and rows are summarize()'s of the scene; extra
    maps a configuration to more (name, {column: text}) rows of its table."""
    print("| SLAM maps | " + " | ".join(label(c) for c in columns) + " |")
    print("|---|" + "---:|" * len(columns))
    print(
        "| mean error of the reliable transmitters, mean over maps (m) | "
        + " | ".join(f"{maps[c][0] / max(maps[c][1], 1):.2f}" for c in columns)
        + " |"
    )
    print(
        "| reliable transmitters more than 2 m off | "
        + " | ".join(f"{maps[c][2]} of {maps[c][3]}" for c in columns)
        + " |"
    )
    print()
    for config in sorted(rows):
        print(f"{CONFIG_NAMES.get(config, config)}:\n")
        print("| Row | Thesis | " + " | ".join(label(c) for c in columns) + " |")
        print("|---|---:|" + "---:|" * len(columns))
        for method, by_column in rows[config].items():
            ts, tt = thesis.get(method, (0, 0))
            cells = []
            for c in columns:
                if c not in by_column:
                    cells.append("-")
                    continue
                s, t, w, b, m = by_column[c]
                cells.append(f"{percent(s, t):.1f} % ({w}) / {percent(b, t):.1f} % / {m}")
            shown = f"{percent(ts, tt):.2f} %" if tt else "–"
            print(f"| {method} | {shown} | " + " | ".join(cells) + " |")
        for name, by_column in (extra or {}).get(config, []):
            print(f"| {name} | | " + " | ".join(by_column.get(c, "-") for c in columns) + " |")
        print()


if __name__ == "__main__":
    main()
