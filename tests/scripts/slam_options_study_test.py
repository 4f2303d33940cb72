#!/usr/bin/env python3
"""scripts/slam_options_study.py on hand-made `fleetmap eval` directories:
columns in the variants' order, sums over the seeds of a group, groups
apart in the order given, merges placed wrong, bad input refused."""

import os
import sys
import unittest

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "..", "scripts"))
sys.path.insert(0, here)
import slam_options_study as sos  # noqa: E402
from noise_study_test import NT3, EvalDirsTestCase, run_main, write_run  # noqa: E402


def run(args):
    return run_main(sos, args)


def write_wrong_merges(directory, rows):
    """DIR/wrong_merges.md with (configuration, hexagon side, rotation error,
    displacement) rows."""
    with open(os.path.join(directory, "wrong_merges.md"), "w") as f:
        f.write("Scenario x.\n\n| Configuration | Hexagon side | User map | Prior map | "
                "Candidate taken | Rotation error | Largest transmitter displacement | "
                "Why it failed |\n|---|---:|---|---|---:|---:|---:|---|\n")
        for config, side, turned, moved in rows:
            f.write(f"| {config} | {side} | track 01 | truth | 3 | {turned} | {moved} | "
                    "wrong association |\n")


class SlamOptionsStudyTest(EvalDirsTestCase):
    def test_variants_in_order_and_groups_apart(self):
        write_run(self.path("d1"), 6, 10, 0, 8, [(5, 1.0, 1)], merged=3)
        write_run(self.path("d2"), 7, 10, 1, 8, [(5, 0.5, 0)], merged=4)
        write_run(self.path("b1"), 5, 10, 2, 8, [(5, 2.0, 2)], merged=1)
        write_run(self.path("h4"), 9, 10, 0, 9, [(5, 0.4, 0)], merged=5)
        write_wrong_merges(self.path("d1"), [])
        # Placed wrong: turned 90.5°, or moved 2.5 m; not a 0.5 m row, not
        # the plain method's, not one placed right.
        write_wrong_merges(self.path("d2"), [(NT3, "1 m", "90.5°", "22.9 m"),
                                             (NT3, "0.5 m", "90.5°", "22.9 m"),
                                             ("Standard, NT = 3", "1 m", "90.5°", "22.9 m"),
                                             (NT3, "1 m", "1.0°", "0.5 m")])
        write_wrong_merges(self.path("b1"), [(NT3, "1 m", "0.3°", "2.5 m")])
        write_wrong_merges(self.path("h4"), [])
        # Given before the defaults: the columns still come in VARIANTS' order;
        # the groups come in the order given.
        text = run([f"room, seeds 1-2:no-count-before:defaults:1={self.path('b1')}",
                    f"room, seeds 1-2:defaults:defaults:1={self.path('d1')}",
                    f"room, seeds 1-2:defaults:defaults:2={self.path('d2')}",
                    f"office, seed 4:defaults:defaults:4={self.path('h4')}"])
        self.assertIn("## room, seeds 1-2 (seeds 1, 2)\n", text)
        self.assertIn("## office, seed 4 (seeds 4)\n", text)
        self.assertLess(text.index("## room"), text.index("## office"))
        self.assertIn("| SLAM maps | defaults | `--no-count-before-first-sighting` (the defaults of "
                      "2026-12-24, evening) |", text)
        self.assertIn("| mean error of the reliable transmitters, mean over maps (m) | "
                      "0.75 | 2.00 |", text)
        self.assertIn(f"| {NT3} | 70.00 % | 65.0 % (1) / 80.0 % / 7 | "
                      "50.0 % (2) / 80.0 % / 1 |", text)
        self.assertIn(f"| {sos.PLACED_WRONG} | | 1 | 1 |", text)
        self.assertIn(f"| {NT3} | 70.00 % | 90.0 % (0) / 90.0 % / 5 |", text)
        self.assertIn(f"| {sos.PLACED_WRONG} | | 0 |", text)

    def test_the_page_names_the_script_that_made_it(self):
        write_run(self.path("d1"), 6, 10, 0, 8, [(5, 1.0, 1)], merged=3)
        write_wrong_merges(self.path("d1"), [])
        arg = f"room, seeds 1-3:defaults:regularized:1={self.path('d1')}"
        self.assertIn("Made by `scripts/run-slam-options-study.sh`", run([arg]))
        text = run(["--made-by=scripts/run-regularized-check.sh", arg])
        self.assertIn("Made by `scripts/run-regularized-check.sh`", text)
        self.assertIn("The merger's options (config/matching-regularized.txtpb):", text)

    def test_a_variant_named_on_the_command_line(self):
        write_run(self.path("d1"), 6, 10, 0, 8, [(5, 1.0, 1)], merged=3)
        write_wrong_merges(self.path("d1"), [])
        text = run(["--made-by=scripts/run-regularized-check.sh --slow",
                    "--variant=slow=`--slow`",
                    f"room, seeds 1-3:slow:regularized:1={self.path('d1')}"])
        self.assertIn("Made by `scripts/run-regularized-check.sh --slow`", text)
        self.assertIn("| SLAM maps | `--slow` |", text)
        self.assertIn(f"| {NT3} | 70.00 % | 60.0 % (0) / 80.0 % / 3 |", text)
        self.assertNotIn("slow", run([f"room:defaults:regularized:1={self.path('d1')}"]))
        with self.assertRaises(SystemExit) as e:
            run(["--variant=slow", f"room:slow:regularized:1={self.path('d1')}"])
        self.assertIn("--variant wants NAME=LABEL (NAME without ':'), not 'slow'",
                      str(e.exception.code))

    def test_title_columns_and_totals(self):
        # Two thresholds of a matching option over two seeds: the totals row
        # sums each column's pairs, the heading and first line say what the
        # columns are.
        write_run(self.path("a1"), 6, 10, 0, 8, [(5, 1.0, 1)], merged=3)
        write_run(self.path("a2"), 5, 9, 0, 8, [(5, 1.0, 1)], merged=3)
        write_run(self.path("b1"), 4, 6, 0, 5, [(5, 1.0, 1)], merged=1)
        for d in ("a1", "a2", "b1"):
            write_wrong_merges(self.path(d), [])
        text = run(["--made-by=scripts/run-reliability-sweep.sh", "--title=the threshold",
                    "--columns=the threshold of each column", "--totals",
                    "--variant=t1=`t: 1`", "--variant=t05=`t: 0.5`",
                    f"room:t1:regularized:1={self.path('a1')}",
                    f"room:t1:regularized:2={self.path('a2')}",
                    f"room:t05:regularized:1={self.path('b1')}"])
        self.assertTrue(text.startswith("# The check stage against the threshold\n"), text)
        self.assertIn("Made by `scripts/run-reliability-sweep.sh` (`fleetmap eval --scenario "
                      "FILE --seed S`, with the threshold of each column).", text)
        self.assertIn("| Row | Thesis | `t: 1` | `t: 0.5` |", text)
        self.assertIn(f"| {sos.COUNTED} | | 19 | 6 |", text)
        self.assertNotIn(sos.COUNTED, run([f"room:defaults:regularized:1={self.path('a1')}"]))
        with self.assertRaises(SystemExit) as e:
            run(["--total", f"room:defaults:regularized:1={self.path('a1')}"])
        self.assertIn("unknown option '--total'", str(e.exception.code))

    def test_bad_input_is_named(self):
        with self.assertRaises(SystemExit) as e:
            run(["1-3:faster:defaults:1=/x"])
        self.assertIn("variant 'faster' is not one of defaults, no-count-before, 30-per-m",
                      str(e.exception.code))
        with self.assertRaises(SystemExit) as e:
            run(["1-3:defaults:1=/x"])
        self.assertIn("expected GROUP:VARIANT:CONFIG:SEED=DIR", str(e.exception.code))
        write_run(self.path("bad"), 6, 10, 0, 8, [(5, 1.0, 1)])
        write_wrong_merges(self.path("bad"), [(NT3, "1 m", "far", "1 m")])
        with self.assertRaises(SystemExit) as e:
            run([f"1-3:defaults:defaults:1={self.path('bad')}"])
        self.assertIn("bad/wrong_merges.md: row", str(e.exception.code))
        self.assertIn("is not a number", str(e.exception.code))


if __name__ == "__main__":
    unittest.main()
