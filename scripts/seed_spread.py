#!/usr/bin/env python3
"""How much the check-stage rows of thesis Tables 4.1 and 4.2 move from one
run of the protocol to the next (docs/evaluation.md, "From one run to the
next"): the thesis gives one run, one number per row; every `fleetmap eval
--seed S` is another run on the same scene (other sensor noise, other
random start poses), so the seeds show how far apart two runs land, whether
the thesis' row lies among ours, and whether a rule that merged no pair
wrongly on some seeds does so on others.

Reads `fleetmap eval -o DIR` directories named on the command line as
CONFIG:SEED=DIR (CONFIG names the matching options; one page section per
CONFIG, in the order first named). Prints Markdown: per configuration and
check-stage row (every hexagon side), the thesis' row, ours summed over the
seeds, the mean and standard deviation of the per-seed rates, the lowest
and highest seed, the seeds that reach the thesis' row and the share of runs that would
reach it if the per-seed rates were normal, the wrong merges accepted and
the merged right, and how many of the wrong merges at 1 m are placed wrong
(eval_tables.placed_wrong); then the rate of every seed.

  python3 scripts/seed_spread.py [--made-by=SCRIPT] [--label=CONFIG=TEXT...]
      [--svg=FILE] CONFIG:SEED=DIR ...

--label shows CONFIG as TEXT in the headings; --made-by names the script in
the page's first line (default scripts/run-seed-spread.sh); --svg also draws
every seed's rate of every row as a dot, one colour per configuration, with
the thesis' row marked, into FILE (written atomically). Only the Python
standard library.
"""

import os
import statistics
import sys
from xml.sax.saxutils import escape

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import eval_tables  # noqa: E402

PROGRAM = "seed_spread.py"

# Hexagon sides in the order of thesis Table 4.2, as the CSVs spell them.
SIDES = ("1", "2", "0.5")


def parse_args(argv):
    """(made_by, labels, svg, runs): runs as (config, seed, directory) in the
    order given; exits naming the argument that is not CONFIG:SEED=DIR, a
    seed that is not a number, an unknown option or a seed named twice."""
    made_by = "scripts/run-seed-spread.sh"
    svg = None
    labels = {}
    runs = []
    seen = set()
    for arg in argv:
        if arg.startswith("--made-by="):
            made_by = arg.split("=", 1)[1]
            continue
        if arg.startswith("--svg="):
            svg = arg.split("=", 1)[1]
            if not svg:
                sys.exit(f"{PROGRAM}: {arg}: expected --svg=FILE")
            continue
        if arg.startswith("--label="):
            name, sep, text = arg[len("--label="):].partition("=")
            if not sep or not name or not text:
                sys.exit(f"{PROGRAM}: {arg}: expected --label=CONFIG=TEXT")
            labels[name] = text
            continue
        if arg.startswith("-"):
            sys.exit(f"{PROGRAM}: {arg}: unknown option")
        spec, sep, directory = arg.partition("=")
        config, colon, seed = spec.rpartition(":")
        if not sep or not colon or not config or not directory:
            sys.exit(f"{PROGRAM}: {arg}: expected CONFIG:SEED=DIR")
        if not seed.isdigit():
            sys.exit(f"{PROGRAM}: {arg}: seed {seed!r} is not a number")
        if (config, int(seed)) in seen:
            sys.exit(f"{PROGRAM}: {arg}: {config} seed {seed} named twice")
        seen.add((config, int(seed)))
        runs.append((config, int(seed), directory))
    return made_by, labels, svg, runs


def check_stage_rows(directory):
    """[(method, side, successful, total, wrong merges, merged right)] of the
    check-stage rows of DIR/table_4_1.csv (1 m) and DIR/table_4_2.csv (its
    other sides), and {(method, side): (thesis successful, thesis total)};
    exits naming the file when a column is missing."""
    rows = []
    thesis = {}
    for name, sides in (("table_4_1.csv", ("1",)), ("table_4_2.csv", ("2", "0.5"))):
        path = os.path.join(directory, name)
        for r in eval_tables.read_csv(directory, name, PROGRAM):
            if r.get("check_stage") != "true" or r.get("hex_side_m") not in sides:
                continue
            for field in ("successful", "total", "wrong_merges", "merged_right",
                          "thesis_successful", "thesis_total"):
                if field not in r:
                    sys.exit(f"{PROGRAM}: {path}: no column {field} (made by an older "
                             "fleetmap eval?)")
            for field in ("successful", "total", "wrong_merges", "merged_right"):
                if not r[field].isdigit():
                    sys.exit(f"{PROGRAM}: {path}: {r['method']}: {field} {r[field]!r} is not "
                             "a count")
            key = (r["method"], r["hex_side_m"])
            rows.append((*key, int(r["successful"]), int(r["total"]), int(r["wrong_merges"]),
                         int(r["merged_right"])))
            if r["thesis_successful"] and r["thesis_total"]:
                thesis[key] = (int(r["thesis_successful"]), int(r["thesis_total"]))
    return rows, thesis


def summarize(runs):
    """{config: {(method, side): {seed: (successful, total, wrong, merged)}}}
    in the order first seen, {config: the thesis' rows} (empty for a scene
    that is not the thesis' room), and {config: the wrong merges of the rows
    at 1 m placed wrong, summed over the seeds}."""
    table = {}
    thesis = {}
    placed = {}
    for config, seed, directory in runs:
        rows, theirs = check_stage_rows(directory)
        thesis.setdefault(config, {}).update(theirs)
        by_row = table.setdefault(config, {})
        for method, side, successful, total, wrong, merged in rows:
            by_row.setdefault((method, side), {})[seed] = (successful, total, wrong, merged)
        placed[config] = placed.get(config, 0) + eval_tables.placed_wrong(directory, PROGRAM)
    return table, thesis, placed


rate = eval_tables.percent


def row_order(keys):
    """Rows as the thesis' tables give them: Table 4.1 (1 m), then Table
    4.2's other sides, 2 m before 0.5 m, each in the order first seen."""
    return sorted(keys, key=lambda k: SIDES.index(k[1]) if k[1] in SIDES else len(SIDES))


def spread(per_seed):
    """Per-seed rates of a row as (mean, standard deviation, lowest,
    highest); the deviation is 0 for one seed."""
    rates = [rate(s, t) for s, t, _, _ in per_seed.values()]
    sd = statistics.stdev(rates) if len(rates) > 1 else 0.0
    return statistics.mean(rates), sd, min(rates), max(rates)


def reaching(per_seed, theirs):
    """How many seeds' rates are at least the thesis' rate."""
    target = rate(*theirs)
    return sum(1 for s, t, _, _ in per_seed.values() if rate(s, t) >= target - 1e-9)


def normal_share(mean, sd, target):
    """The share of runs at or above TARGET (percent) if the per-seed rates
    were normal with MEAN and SD; None for a deviation of 0."""
    if sd <= 0:
        return None
    return 100.0 * (1.0 - statistics.NormalDist(mean, sd).cdf(target))


# Dot colours of the configurations, in the order first named.
COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd")


def draw_svg(table, thesis, labels):
    """An SVG strip plot of the configurations run on the thesis' room (with
    a thesis row; the others are left out): per row (the order of row_order)
    one band, per configuration one line of dots, one dot per seed at its
    success rate (0-100 %), and a black tick at the thesis' rate."""
    configs = [c for c in table if thesis.get(c)]
    keys = row_order(list(dict.fromkeys(k for c in configs for k in table[c])))
    theirs_of = {k: v for c in configs for k, v in thesis[c].items()}
    left, right, top, line_h = 250, 20, 50, 14
    band_h = line_h * len(configs) + 10
    width = 900
    plot_w = width - left - right
    height = top + band_h * len(keys) + 40 + 18 * len(configs)

    def x(percent):
        return left + plot_w * percent / 100.0

    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
           f'font-family="sans-serif" font-size="12">',
           f'<rect width="{width}" height="{height}" fill="white"/>',
           f'<text x="{left}" y="20" font-size="14">Success rate of every run (seed) '
           'of each check-stage row; black tick: the thesis\' one run</text>']
    for tick in range(0, 101, 10):
        out.append(f'<line x1="{x(tick):.1f}" y1="{top - 5}" x2="{x(tick):.1f}" '
                   f'y2="{top + band_h * len(keys)}" stroke="#dddddd"/>')
        out.append(f'<text x="{x(tick):.1f}" y="{top + band_h * len(keys) + 15}" '
                   f'text-anchor="middle">{tick} %</text>')
    for i, key in enumerate(keys):
        y0 = top + band_h * i
        if i % 2:
            out.append(f'<rect x="0" y="{y0}" width="{width}" height="{band_h}" '
                       'fill="#f4f4f4" fill-opacity="0.6"/>')
        out.append(f'<text x="{left - 8}" y="{y0 + band_h / 2 + 4:.1f}" text-anchor="end">'
                   f'{escape(key[0].replace(" + Check stage", ""))}, {escape(key[1])} m</text>')
        theirs = theirs_of.get(key)
        if theirs:
            tx = x(rate(*theirs))
            out.append(f'<line class="thesis" x1="{tx:.1f}" y1="{y0 + 2}" x2="{tx:.1f}" '
                       f'y2="{y0 + band_h - 2}" stroke="black" stroke-width="2"/>')
        for c, config in enumerate(configs):
            cy = y0 + 5 + line_h * c + line_h / 2
            for seed, (successful, total, _, _) in sorted(table[config].get(key, {}).items()):
                out.append(f'<circle class="run" cx="{x(rate(successful, total)):.1f}" '
                           f'cy="{cy:.1f}" r="4" fill="{COLOURS[c % len(COLOURS)]}" '
                           f'fill-opacity="0.6"><title>{escape(labels.get(config, config))}, '
                           f'seed {seed}: {rate(successful, total):.1f} %</title></circle>')
    legend_y = top + band_h * len(keys) + 35
    for c, config in enumerate(configs):
        y = legend_y + 18 * c
        out.append(f'<circle cx="{left}" cy="{y - 4}" r="4" '
                   f'fill="{COLOURS[c % len(COLOURS)]}"/>')
        out.append(f'<text x="{left + 10}" y="{y}">{escape(labels.get(config, config))}</text>')
    out.append("</svg>")
    return "\n".join(out) + "\n"


def main():
    made_by, labels, svg, runs = parse_args(sys.argv[1:])
    if not runs:
        sys.exit(__doc__)
    table, thesis, placed = summarize(runs)
    if svg:
        eval_tables.write_atomically(svg, draw_svg(table, thesis, labels), PROGRAM)
    print("# The check-stage rows from one run to the next\n")
    print(f"Made by `{made_by}` (`fleetmap eval --scenario FILE --seed S`, one run per seed: "
          "other sensor noise and other random start poses on the same tracks). "
          "The thesis reports one run per row. With n seeds, another run lands between "
          "the lowest and the highest seed with probability (n − 1)/(n + 1) (for n = 12, "
          "85 %), whatever the distribution of the rates.\n")
    for config, rows in table.items():
        seeds = sorted({s for per_seed in rows.values() for s in per_seed})
        n = len(seeds)
        plural = "s" if n != 1 else ""
        print(f"## {labels.get(config, config)} ({n} seed{plural}: {seeds[0]}–{seeds[-1]})\n")
        print("| Row | Hexagon side | Thesis | Ours, summed over the seeds | Mean per seed "
              "(standard deviation) | Lowest–highest seed | Seeds at or above the thesis | "
              "Runs at or above the thesis, normal fit | Wrong merges accepted | Merged right |")
        print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
        for key in row_order(rows):
            per_seed = rows[key]
            successful = sum(v[0] for v in per_seed.values())
            total = sum(v[1] for v in per_seed.values())
            wrong = sum(v[2] for v in per_seed.values())
            merged = sum(v[3] for v in per_seed.values())
            mean, sd, low, high = spread(per_seed)
            theirs = thesis[config].get(key)
            thesis_cell = f"{rate(*theirs):.2f} %" if theirs else ""
            reach = f"{reaching(per_seed, theirs)} of {len(per_seed)}" if theirs else ""
            share = normal_share(mean, sd, rate(*theirs)) if theirs else None
            share_cell = f"{share:.1f} %" if share is not None else ""
            print(f"| {key[0]} | {key[1]} m | {thesis_cell} | {successful}/{total} "
                  f"({rate(successful, total):.1f} %) | {mean:.1f} % ({sd:.1f}) | "
                  f"{low:.1f}–{high:.1f} % | {reach} | {share_cell} | {wrong} | {merged} |")
        print()
        print(f"Of the wrong merges at 1 m, {placed[config]} placed wrong (turned more than 10° or "
              "a transmitter displaced more than 2 m; the rest are placed right and fail 4.2 on "
              "an association).\n")
        print("Success rate of every seed (wrong merges accepted in brackets):\n")
        print("| Row | Hexagon side | " + " | ".join(str(s) for s in seeds) + " |")
        print("|---|---:|" + "---:|" * n)
        for key in row_order(rows):
            cells = []
            for s in seeds:
                v = rows[key].get(s)
                cells.append("" if not v else f"{rate(v[0], v[1]):.1f}" +
                             (f" ({v[2]})" if v[2] else ""))
            print(f"| {key[0]} | {key[1]} m | " + " | ".join(cells) + " |")
        print()


if __name__ == "__main__":
    main()
