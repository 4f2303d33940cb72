#!/usr/bin/env python3
"""scripts/slam_options_study.py on hand-made `fleetmap eval` directories:
columns in the variants' order, sums over the seeds of a group, groups
apart, unknown variants refused."""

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


class SlamOptionsStudyTest(EvalDirsTestCase):
    def test_variants_in_order_and_groups_apart(self):
        write_run(self.path("d1"), 6, 10, 0, 8, [(5, 1.0, 1)], merged=3)
        write_run(self.path("d2"), 7, 10, 1, 8, [(5, 0.5, 0)], merged=4)
        write_run(self.path("b1"), 5, 10, 2, 8, [(5, 2.0, 2)], merged=1)
        write_run(self.path("h4"), 9, 10, 0, 9, [(5, 0.4, 0)], merged=5)
        # Given before the defaults: the columns still come in VARIANTS' order.
        text = run([f"1-2:before:defaults:1={self.path('b1')}",
                    f"1-2:defaults:defaults:1={self.path('d1')}",
                    f"1-2:defaults:defaults:2={self.path('d2')}",
                    f"4-4:defaults:defaults:4={self.path('h4')}"])
        self.assertIn("## Seeds 1, 2\n", text)
        self.assertIn("## Seeds 4\n", text)
        self.assertIn("| SLAM maps | defaults | before 2026-12-24", text)
        self.assertIn("| mean error of the reliable transmitters, mean over maps (m) | "
                      "0.75 | 2.00 |", text)
        self.assertIn(f"| {NT3} | 70.00 % | 65.0 % (1) / 80.0 % / 7 | "
                      "50.0 % (2) / 80.0 % / 1 |", text)
        self.assertIn(f"| {NT3} | 70.00 % | 90.0 % (0) / 90.0 % / 5 |", text)

    def test_an_unknown_variant_is_named(self):
        with self.assertRaises(SystemExit) as e:
            run(["1-3:faster:defaults:1=/x"])
        self.assertIn("variant 'faster' is not one of defaults, before, 30-per-m",
                      str(e.exception.code))
        with self.assertRaises(SystemExit) as e:
            run(["1-3:defaults:1=/x"])
        self.assertIn("expected GROUP:VARIANT:CONFIG:SEED=DIR", str(e.exception.code))


if __name__ == "__main__":
    unittest.main()
