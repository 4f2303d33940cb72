#!/usr/bin/env python3
"""How the check-stage rows of thesis Table 4.1 depend on Channel-SLAM's
options (docs/evaluation.md, "Counting before the first sighting").

Reads `fleetmap eval -o DIR` directories named on the command line as
GROUP:VARIANT:CONFIG:SEED=DIR, where GROUP names a set of seeds (it stands
where noise_study.py's scene does), VARIANT one
of VARIANTS below and CONFIG the matching options (as in
scripts/noise_study.py, whose reading it shares). Prints Markdown: per group,
the SLAM maps' errors per variant, and per configuration the check-stage
rows summed over the seeds beside the thesis' row.

  python3 scripts/slam_options_study.py 1-3:defaults:defaults:1=/tmp/a ...
"""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import noise_study  # noqa: E402

# What the variant names of scripts/run-slam-options-study.sh stand for, in
# the order shown.
VARIANTS = {
    "defaults": "defaults",
    "before": "before 2026-12-24 (`--no-count-before-first-sighting`)",
    "30-per-m": "defaults, `--transmitter-particles-per-m 30`",
}

PROGRAM = "slam_options_study.py"


def known_variant(name):
    if name not in VARIANTS:
        raise ValueError("is not one of " + ", ".join(VARIANTS))
    return name


def main():
    runs = noise_study.parse_args(sys.argv[1:], variant=known_variant, name="variant",
                                  program=PROGRAM, scene="group")
    if not runs:
        sys.exit(__doc__)
    rows, maps, seeds, thesis = noise_study.summarize(runs)
    print("# The check stage against Channel-SLAM's options\n")
    print(
        "Made by `scripts/run-slam-options-study.sh` (`fleetmap eval --seed S` on the "
        "symmetric room's walks, with the SLAM options of each column). Rows: thesis "
        "Table 4.1's check-stage rows at 1 m, successful of total summed over the seeds, "
        "the wrong merges accepted in brackets, the evidence bound (docs/evaluation.md) "
        "after the slash, and after the second the successes that combined the maps "
        "(\"Merged right\").\n"
    )
    for group in sorted(rows):
        variants = [v for v in VARIANTS if v in maps[group]]
        print(f"## Seeds {', '.join(sorted(seeds[group]))}\n")
        noise_study.print_tables(maps[group], rows[group], thesis, variants, VARIANTS.get)


if __name__ == "__main__":
    main()
