#!/usr/bin/env python3
"""scripts/noise_study.py on hand-made `fleetmap eval` directories: sums over
seeds, the maps counted once per scene, factor and seed, bad arguments."""

import contextlib
import io
import os
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..",
                                "scripts"))
import noise_study as ns  # noqa: E402

NT3 = "Standard, NT = 3 + Check stage"


def write_run(directory, successful, total, wrong, bound, maps, thesis="70,100", merged=2):
    """One eval directory: an NT = 3 row with and without the check stage
    and the thesis' row beside them (THESIS: "successful,total", "," for
    none, None for no such columns), the check stage's merged right
    (MERGED; None for no such column), its evidence bound at 1 m (and a 2 m
    one that must be ignored), and the maps' errors as (reliable, mean,
    off)."""
    os.makedirs(directory)
    with open(os.path.join(directory, "table_4_1.csv"), "w") as f:
        columns = "" if thesis is None else ",thesis_successful,thesis_total"
        cells = "" if thesis is None else "," + thesis
        if merged is not None:
            columns += ",merged_right"
        f.write("method,hex_side_m,check_stage,successful,unsuccessful,total,success_rate,"
                f"wrong_merges,excluded{columns}\n")
        plain = ",1" if merged is not None else ""
        mine = f",{merged}" if merged is not None else ""
        f.write(f'"Standard, NT = 3",1,false,1,{total - 1},{total},0,{total - 1},0{cells}'
                f'{plain}\n')
        f.write(f'"{NT3}",1,true,{successful},{total - successful},{total},0,{wrong},0'
                f'{cells}{mine}\n')
    with open(os.path.join(directory, "evidence_bound.csv"), "w") as f:
        f.write("method,hex_side_m,successful,total,success_rate,wrong_merges,"
                "ambiguous_right,evidence_bound,evidence_bound_rate,"
                "evidence_bound_unassociated\n")
        f.write(f'"{NT3}",2,0,{total},0,0,0,999,0,0\n')
        f.write(f'"{NT3}",1,{successful},{total},0,{wrong},0,{bound},0,{bound}\n')
    with open(os.path.join(directory, "maps.csv"), "w") as f:
        f.write("map,transmitters,reliable,mean_error_m,worst_error_m,off,hexagons\n")
        for i, (reliable, mean, off) in enumerate(maps):
            f.write(f'"track {i + 1:02d}",{reliable + 1},{reliable},{mean},{mean},{off},'
                    f'"1 m: 9"\n')


def run_main(module, args):
    """What module.main() prints with args on its command line."""
    out = io.StringIO()
    saved = sys.argv
    sys.argv = [module.PROGRAM] + args
    try:
        with contextlib.redirect_stdout(out):
            module.main()
    finally:
        sys.argv = saved
    return out.getvalue()


def run(args):
    return run_main(ns, args)


class EvalDirsTestCase(unittest.TestCase):
    """A temporary directory for hand-made eval directories."""

    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = self.tmp.name

    def tearDown(self):
        self.tmp.cleanup()

    def path(self, name):
        return os.path.join(self.dir, name)


class NoiseStudyTest(EvalDirsTestCase):

    def test_rows_sum_over_seeds_and_maps_count_once(self):
        # Factor 1: two seeds, each with both configurations; factor 0: one seed.
        write_run(self.path("a1"), 6, 10, 1, 8, [(5, 1.0, 1), (5, 0.5, 0)])
        write_run(self.path("a2"), 3, 10, 0, 7, [(4, 2.0, 2)])
        write_run(self.path("b1"), 9, 10, 4, 9, [(5, 1.0, 1), (5, 0.5, 0)])
        write_run(self.path("b2"), 2, 10, 2, 6, [(4, 2.0, 2)])
        write_run(self.path("c1"), 10, 10, 0, 10, [(5, 0.25, 0), (0, 0.0, 0)], merged=7)
        text = run([
            f"room:1:defaults:1={self.path('a1')}", f"room:1:defaults:2={self.path('a2')}",
            f"room:1:regularized:1={self.path('b1')}",
            f"room:1:regularized:2={self.path('b2')}",
            f"room:0:defaults:1={self.path('c1')}"])
        self.assertIn("## room (seeds 1, 2)", text)
        # Maps: per factor, the mean over maps with a reliable transmitter
        # ((1.0 + 0.5 + 2.0) / 3 at x1; the empty map left out at x0), each
        # seed's maps counted once although two configurations read them.
        self.assertIn("| mean error of the reliable transmitters, mean over maps (m) | "
                      "1.17 | 0.25 |", text)
        self.assertIn("| reliable transmitters more than 2 m off | 3 of 14 | 0 of 5 |", text)
        # Rows: 9 of 20 (1 wrong, bound 15 of 20, 2 + 2 merged right) at x1,
        # 10 of 10 (7 merged right) at x0; the thesis' row of the files
        # (70/100) beside them; the 2 m bound line ignored.
        self.assertIn(f"| {NT3} | 70.00 % | 45.0 % (1) / 75.0 % / 4 | "
                      "100.0 % (0) / 100.0 % / 7 |", text)
        self.assertIn(f"| {NT3} | 70.00 % | 55.0 % (6) / 75.0 % / 4 | - |", text)
        self.assertIn("The thesis' options (no --config):", text)
        self.assertIn("The merger's options (config/matching-regularized.txtpb):", text)
        # Only check-stage rows are reported.
        self.assertNotIn("| Standard, NT = 3 |", text)

    def test_a_row_the_thesis_lacks_shows_a_dash(self):
        write_run(self.path("a"), 6, 10, 1, 8, [(5, 1.0, 1)], thesis=",")
        text = run([f"room:1:defaults:1={self.path('a')}"])
        self.assertIn(f"| {NT3} | – | 60.0 % (1) / 80.0 % / 2 |", text)

    def test_a_scene_without_thesis_rows_shows_none_of_another_scenes(self):
        # fleetmap eval writes no thesis row for a scene that is not the
        # thesis' room; the room's row must not stand beside the office's.
        write_run(self.path("room"), 6, 10, 1, 8, [(5, 1.0, 1)])
        write_run(self.path("office"), 7, 10, 0, 9, [(5, 1.0, 1)], thesis=",")
        text = run([f"room:1:defaults:1={self.path('room')}",
                    f"office:1:defaults:1={self.path('office')}"])
        self.assertIn(f"| {NT3} | 70.00 % | 60.0 % (1) / 80.0 % / 2 |", text)
        self.assertIn(f"| {NT3} | – | 70.0 % (0) / 90.0 % / 2 |", text)

    def test_bad_arguments_name_the_argument(self):
        write_run(self.path("old"), 6, 10, 1, 8, [(5, 1.0, 1)], thesis=None)
        write_run(self.path("bad"), 6, 10, 1, 8, [(5, 1.0, 1)], thesis="x,100")
        write_run(self.path("unmerged"), 6, 10, 1, 8, [(5, 1.0, 1)], merged=None)
        for bad, message in [("room:1:defaults=/x", "expected SCENE:FACTOR:CONFIG:SEED=DIR"),
                             ("room:one:defaults:1=/x", "factor 'one' is not a number"),
                             (f"room:1:defaults:1={self.path('none')}",
                              "none/table_4_1.csv: No such file or directory"),
                             (f"room:1:defaults:1={self.path('old')}",
                              "old/table_4_1.csv: no column thesis_successful"),
                             (f"room:1:defaults:1={self.path('bad')}",
                              f"bad/table_4_1.csv: {NT3}: thesis_successful 'x' is not a count"),
                             (f"room:1:defaults:1={self.path('unmerged')}",
                              "unmerged/table_4_1.csv: no column merged_right")]:
            with self.assertRaises(SystemExit) as e:
                run([bad])
            self.assertIn(message, str(e.exception.code))


if __name__ == "__main__":
    unittest.main()
