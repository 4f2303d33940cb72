#!/usr/bin/env python3
"""How the check-stage rows of thesis Table 4.1 depend on Channel-SLAM's
options (docs/evaluation.md, "Counting before the first sighting",
"Regularized resampling", "Regularized resampling by default").

Reads `fleetmap eval -o DIR` directories named on the command line as
GROUP:VARIANT:CONFIG:SEED=DIR, where GROUP names a set of seeds (it stands
where noise_study.py's scene does), VARIANT one
of VARIANTS below and CONFIG the matching options (as in
scripts/noise_study.py, whose reading it shares). Prints Markdown: per group,
the SLAM maps' errors per variant, and per configuration the check-stage
rows summed over the seeds beside the thesis' row.

  python3 scripts/slam_options_study.py [--made-by=SCRIPT] [--title=TEXT]
      [--columns=TEXT] [--totals] [--variant=NAME=LABEL...]
      1-3:defaults:defaults:1=/tmp/a ...

--made-by names the script in the page's first line (default
scripts/run-slam-options-study.sh); --title ends the page's heading "The
check stage against ..." (default: Channel-SLAM's options); --columns says
in the first line what differs
between the columns (default: "the SLAM options of each column"); --totals
adds a row of the pairs each of the four rows counted, the rest excluded
(for columns that change which pairs can be matched); --variant adds a
variant NAME, shown as LABEL after those of VARIANTS
(scripts/run-regularized-check.sh names its runs' flags so;
scripts/run-reliability-sweep.sh its matching options).
"""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import eval_tables  # noqa: E402
import noise_study  # noqa: E402

# What the variant names of scripts/run-slam-options-study.sh stand for, in
# the order shown.
VARIANTS = {
    "defaults": "defaults",
    "no-count-before": "`--no-count-before-first-sighting` (the defaults of 2026-12-24, evening)",
    "30-per-m": "`--transmitter-particles-per-m 30`",
    "reg-0.25": "`--regularization 0.25`",
    "200-particles": "`--transmitter-particles 200`",
    "no-reg": "`--regularization 0`",
    "until-2026-12-24": "`--regularization 0 --transmitter-particles 200 "
                        "--no-count-before-first-sighting` (the defaults until 2026-12-24)",
}

COUNTED = "pairs counted (the rest excluded), the four rows"
PLACED_WRONG = ("placed wrong (turned more than 10° or a transmitter displaced more than "
                "2 m), the four rows")


PROGRAM = "slam_options_study.py"


def known_variant(variants):
    def check(name):
        if name not in variants:
            raise ValueError("is not one of " + ", ".join(variants))
        return name
    return check


def main():
    argv = sys.argv[1:]
    made_by = "scripts/run-slam-options-study.sh"
    title = "Channel-SLAM's options"
    columns = "the SLAM options of each column"
    totals = False
    variants = dict(VARIANTS)
    while argv and argv[0].startswith("--"):
        flag, sep, value = argv.pop(0).partition("=")
        if flag == "--made-by" and sep:
            made_by = value
        elif flag == "--title" and sep:
            title = value
        elif flag == "--columns" and sep:
            columns = value
        elif flag == "--totals" and not sep:
            totals = True
        elif flag == "--variant":
            name, sep, label = value.partition("=")
            if not name or not sep or not label or ":" in name:
                sys.exit(f"{PROGRAM}: --variant wants NAME=LABEL (NAME without ':'), not "
                         f"'{name}{sep}{label}'")
            variants[name] = label
        else:
            sys.exit(f"{PROGRAM}: unknown option '{flag}{sep}{value}'\n{__doc__}")
    runs = noise_study.parse_args(argv, variant=known_variant(variants), name="variant",
                                  program=PROGRAM, scene="group")
    if not runs:
        sys.exit(__doc__)
    rows, maps, seeds, thesis = noise_study.summarize(runs)
    placed = {}  # (group, config) -> {variant: count}
    for group, variant, config, _, directory in runs:
        cell = placed.setdefault((group, config), {})
        cell[variant] = cell.get(variant, 0) + eval_tables.placed_wrong(directory, PROGRAM)
    print(f"# The check stage against {title}\n")
    print(
        f"Made by `{made_by}` (`fleetmap eval --scenario FILE "
        f"--seed S`, with {columns}). Rows: thesis "
        "Table 4.1's check-stage rows at 1 m, successful of total summed over the seeds, "
        "the wrong merges accepted in brackets, the evidence bound (docs/evaluation.md) "
        "after the slash, and after the second the successes that combined the maps "
        "(\"Merged right\"); then how many of the four rows' wrong merges are placed "
        "wrong.\n"
    )
    for group in rows:  # in the order given
        shown = [v for v in variants if v in maps[group]]
        print(f"## {group} (seeds {', '.join(sorted(seeds[group], key=int))})\n")
        extra = {}
        for config, by_method in rows[group].items():
            extra[config] = []
            if totals:
                counted = {v: " / ".join(str(cells[v][1]) for cells in by_method.values()
                                         if v in cells) for v in shown}
                extra[config].append((COUNTED, counted))
            extra[config].append(
                (PLACED_WRONG, {v: str(n) for v, n in placed[(group, config)].items()}))
        noise_study.print_tables(maps[group], rows[group], thesis[group], shown, variants.get, extra)


if __name__ == "__main__":
    main()
