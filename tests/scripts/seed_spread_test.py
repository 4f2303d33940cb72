#!/usr/bin/env python3
"""scripts/seed_spread.py on hand-made `fleetmap eval` directories: sums,
mean and spread over the seeds, the seeds that reach the thesis' row, rows
in the thesis' order, configurations apart, bad input refused."""

import os
import sys
import unittest
import xml.etree.ElementTree as ET

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "..", "scripts"))
sys.path.insert(0, here)
import seed_spread as ss  # noqa: E402
from noise_study_test import NT3, EvalDirsTestCase, run_main  # noqa: E402
from slam_options_study_test import write_wrong_merges  # noqa: E402

HEADER = ("method,hex_side_m,check_stage,successful,unsuccessful,total,success_rate,"
          "wrong_merges,excluded,thesis_successful,thesis_total,merged_right\n")


def write_tables(directory, rows, thesis="80,100", wrong_merges=()):
    """DIR/table_4_1.csv and table_4_2.csv: every (side, successful, total,
    wrong, merged) of ROWS as the NT = 3 check-stage row of that side (1 m
    in Table 4.1, the others in 4.2), beside a plain row that must be
    ignored; THESIS "successful,total" or "," for none; DIR/wrong_merges.md
    with the WRONG_MERGES rows of write_wrong_merges."""
    os.makedirs(directory)
    write_wrong_merges(directory, wrong_merges)
    with open(os.path.join(directory, "table_4_1.csv"), "w") as f1, \
            open(os.path.join(directory, "table_4_2.csv"), "w") as f2:
        f1.write(HEADER)
        f2.write(HEADER)
        f1.write(f'"Standard, NT = 3",1,false,99,1,100,0.99,1,0,{thesis},99\n')
        for side, successful, total, wrong, merged in rows:
            f = f1 if side == "1" else f2
            f.write(f'"{NT3}",{side},true,{successful},{total - successful},{total},0,'
                    f'{wrong},0,{thesis},{merged}\n')


def run(args):
    return run_main(ss, args)


def table_row(text, start):
    """The cells of the first Markdown row of TEXT after START that begins
    with | NT3 |."""
    rest = text[text.index(start):]
    line = next(ln for ln in rest.splitlines() if ln.startswith(f"| {NT3} | 1 m"))
    return [c.strip() for c in line.strip("|").split("|")]


class SeedSpreadTest(EvalDirsTestCase):
    def test_sums_spread_and_seeds_reaching_the_thesis(self):
        # Thesis 80/100 = 80 %; seed 1 70 %, seed 2 80 % (reaches it), seed 3 90 %.
        # Wrong merges at 1 m: seed 1 one turned 90°, seed 3 one placed right
        # and one moved 2.5 m; a 2 m row's and a placed-right one do not count.
        write_tables(self.path("a1"), [("1", 7, 10, 1, 2), ("2", 5, 10, 0, 0)],
                     wrong_merges=[(NT3, "1 m", "90.0°", "0.4 m")])
        write_tables(self.path("a2"), [("1", 8, 10, 0, 3), ("2", 6, 10, 0, 1)])
        write_tables(self.path("a3"), [("1", 9, 10, 2, 4), ("2", 7, 10, 1, 0)],
                     wrong_merges=[(NT3, "1 m", "0.5°", "0.3 m"), (NT3, "1 m", "1.0°", "2.5 m"),
                                   (NT3, "2 m", "90.0°", "0.1 m")])
        text = run([f"merger:{s}={self.path('a' + str(s))}" for s in (1, 2, 3)] +
                   ["--label=merger=The merger's matching"])
        self.assertIn("## The merger's matching (3 seeds: 1–3)", text)
        cells = table_row(text, "## The merger's")
        self.assertEqual(cells[2], "80.00 %")
        self.assertEqual(cells[3], "24/30 (80.0 %)")
        self.assertEqual(cells[4], "80.0 % (10.0)")
        self.assertEqual(cells[5], "70.0–90.0 %")
        self.assertEqual(cells[6], "2 of 3")
        self.assertEqual(cells[7], "50.0 %")  # the thesis' 80 % is the mean
        self.assertEqual(cells[8], "3")
        self.assertEqual(cells[9], "9")
        # 1 m (Table 4.1) before 2 m (Table 4.2); the plain row is not shown.
        self.assertLess(text.index(f"| {NT3} | 1 m"), text.index(f"| {NT3} | 2 m"))
        self.assertNotIn("99/", text)
        # 2 m: 50, 60, 70 %, two deviations below the thesis' 80 %.
        line = next(ln for ln in text.splitlines() if ln.startswith(f"| {NT3} | 2 m | 80.00"))
        self.assertIn("| 0 of 3 | 2.3 % |", line)
        self.assertIn("Of the wrong merges at 1 m, 2 placed wrong", text)
        # Every seed's rate, in seed order, its wrong merges in brackets.
        self.assertIn(f"| {NT3} | 2 m | 50.0 | 60.0 | 70.0 (1) |", text)
        self.assertIn(f"| {NT3} | 1 m | 70.0 (1) | 80.0 | 90.0 (2) |", text)

    def test_configurations_apart_in_the_order_named_and_no_thesis_row(self):
        write_tables(self.path("b1"), [("1", 5, 10, 0, 0)], thesis=",")
        write_tables(self.path("a1"), [("1", 9, 10, 0, 0)], thesis=",")
        write_tables(self.path("a2"), [("1", 7, 10, 0, 0)], thesis=",")
        text = run([f"strict:1={self.path('b1')}", f"loose:2={self.path('a2')}",
                    f"loose:1={self.path('a1')}"])
        self.assertLess(text.index("## strict (1 seed: 1–1)"), text.index("## loose (2 seeds: 1–2)"))
        strict = table_row(text, "## strict")
        self.assertEqual(strict[2], "")   # no thesis row: nothing to reach
        self.assertEqual(strict[6], "")
        self.assertEqual(strict[7], "")
        self.assertEqual(strict[4], "50.0 % (0.0)")
        loose = table_row(text, "## loose")
        self.assertEqual(loose[3], "16/20 (80.0 %)")
        self.assertIn(f"| {NT3} | 1 m | 90.0 | 70.0 |", text)

    def test_picture_has_a_dot_per_run_and_a_tick_per_thesis_row(self):
        write_tables(self.path("a1"), [("1", 7, 10, 1, 2), ("0.5", 5, 10, 0, 0)])
        write_tables(self.path("a2"), [("1", 8, 10, 0, 3), ("0.5", 6, 10, 0, 1)])
        write_tables(self.path("b1"), [("1", 2, 10, 5, 1), ("0.5", 1, 10, 6, 0)])
        # Another scene, not the thesis' room: on the page, not in the picture.
        write_tables(self.path("o1"), [("1", 9, 10, 0, 5)], thesis=",")
        svg = self.path("spread.svg")
        text = run([f"--svg={svg}", f"mine:1={self.path('a1')}", f"mine:2={self.path('a2')}",
                    f"theirs:1={self.path('b1')}", "--label=theirs=The <thesis'> options",
                    f"office:1={self.path('o1')}"])
        self.assertIn("## office (1 seed: 1–1)", text)
        self.assertFalse(os.path.exists(svg + ".tmp"))
        root = ET.parse(svg).getroot()  # well-formed, the label escaped
        ns = "{http://www.w3.org/2000/svg}"
        dots = [c for c in root.iter(ns + "circle") if c.get("class") == "run"]
        self.assertEqual(len(dots), 6)  # 2 rows x (2 seeds + 1 seed)
        ticks = [t for t in root.iter(ns + "line") if t.get("class") == "thesis"]
        self.assertEqual(len(ticks), 2)
        titles = sorted(d.find(ns + "title").text for d in dots)
        self.assertIn("mine, seed 2: 80.0 %", titles)
        self.assertIn("The <thesis'> options, seed 1: 10.0 %", titles)
        # 0-100 % spans the plot: 80 % lies right of 70 %.
        x = {d.find(ns + "title").text: float(d.get("cx")) for d in dots}
        self.assertLess(x["mine, seed 1: 70.0 %"], x["mine, seed 2: 80.0 %"])

    def test_bad_input_is_refused_by_name(self):
        write_tables(self.path("a1"), [("1", 7, 10, 1, 2)])
        for args, message in [
            (["merger=" + self.path("a1")], "expected CONFIG:SEED=DIR"),
            (["merger:x=" + self.path("a1")], "seed 'x' is not a number"),
            (["merger:1=" + self.path("a1"), "merger:1=" + self.path("a1")], "named twice"),
            (["--seeds=3"], "--seeds=3: unknown option"),
            (["--label=merger"], "expected --label=CONFIG=TEXT"),
            (["--svg="], "expected --svg=FILE"),
            (["--svg=" + os.path.join(self.path("none"), "x.svg"), "merger:1=" + self.path("a1")],
             os.path.join(self.path("none"), "x.svg")),
            (["merger:1=" + self.path("none")], os.path.join(self.path("none"), "table_4_1.csv")),
        ]:
            with self.subTest(args=args):
                with self.assertRaises(SystemExit) as e:
                    run(args)
                self.assertIn(message, str(e.exception))
        # A table of an older fleetmap eval, without merged_right.
        os.makedirs(self.path("old"))
        for name in ("table_4_1.csv", "table_4_2.csv"):
            with open(os.path.join(self.path("old"), name), "w") as f:
                f.write("method,hex_side_m,check_stage,successful,total,wrong_merges,"
                        "thesis_successful,thesis_total\n")
                f.write(f'"{NT3}",1,true,7,10,0,80,100\n')
        with self.assertRaises(SystemExit) as e:
            run(["merger:1=" + self.path("old")])
        self.assertIn("table_4_1.csv: no column merged_right", str(e.exception))


if __name__ == "__main__":
    unittest.main()
