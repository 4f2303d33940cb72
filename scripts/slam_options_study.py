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

  python3 scripts/slam_options_study.py [--made-by=SCRIPT] [--variant=NAME=LABEL...]
      1-3:defaults:defaults:1=/tmp/a ...

--made-by names the script in the page's first line (default
scripts/run-slam-options-study.sh); --variant adds a variant NAME, shown as
LABEL after those of VARIANTS (scripts/run-regularized-check.sh names its
runs' flags so).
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
    if argv and argv[0].startswith("--made-by="):
        made_by = argv.pop(0).split("=", 1)[1]
    variants = dict(VARIANTS)
    while argv and argv[0].startswith("--variant="):
        name, sep, label = argv.pop(0)[len("--variant="):].partition("=")
        if not name or not sep or not label or ":" in name:
            sys.exit(f"{PROGRAM}: --variant wants NAME=LABEL (NAME without ':'), not "
                     f"'{name}{sep}{label}'")
        variants[name] = label
    runs = noise_study.parse_args(argv, variant=known_variant(variants), name="variant",
                                  program=PROGRAM, scene="group")
    if not runs:
        sys.exit(__doc__)
    rows, maps, seeds, thesis = noise_study.summarize(runs)
    placed = {}  # (group, config) -> {variant: count}
    for group, variant, config, _, directory in runs:
        cell = placed.setdefault((group, config), {})
        cell[variant] = cell.get(variant, 0) + eval_tables.placed_wrong(directory, PROGRAM)
    print("# The check stage against Channel-SLAM's options\n")
    print(
        f"Made by `{made_by}` (`fleetmap eval --scenario FILE "
        "--seed S`, with the SLAM options of each column). Rows: thesis "
        "Table 4.1's check-stage rows at 1 m, successful of total summed over the seeds, "
        "the wrong merges accepted in brackets, the evidence bound (docs/evaluation.md) "
        "after the slash, and after the second the successes that combined the maps "
        "(\"Merged right\"); then how many of the four rows' wrong merges are placed "
        "wrong.\n"
    )
    for group in rows:  # in the order given
        shown = [v for v in variants if v in maps[group]]
        print(f"## {group} (seeds {', '.join(sorted(seeds[group]))})\n")
        extra = {config: [(PLACED_WRONG, {v: str(n) for v, n in placed[(group, config)].items()})]
                 for config in rows[group]}
        noise_study.print_tables(maps[group], rows[group], thesis[group], shown, variants.get, extra)


if __name__ == "__main__":
    main()
