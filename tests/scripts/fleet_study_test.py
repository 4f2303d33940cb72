#!/usr/bin/env python3
"""scripts/fleet_study.py on hand-made rows: the transform algebra, and the
rescue and veto rules on three maps whose true placements are known."""

import contextlib
import io
import math
import os
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..",
                                "scripts"))
import fleet_study as fs  # noqa: E402
import selection_study as ss  # noqa: E402

POINTS = [(0.0, 0.0), (4.0, 0.0), (0.0, 6.0), (5.0, 5.0)]


def candidate(transform, right, informative, marked=0, associations=4):
    return {"right": right, "associations": associations, "compared": informative + 2,
            "informative": informative, "marked": marked, "unassociated_seen": 0,
            "unclear": False, "rotation_error_deg": 0.0 if right else 90.0,
            "placement_error_m": 0.0 if right else 8.0, "user_from_prior": list(transform)}


def pair(user, prior, candidates, plain_right):
    transforms = [tuple(c["user_from_prior"]) for c in candidates]
    apart = [fs.apart(a, b, POINTS) for a in transforms for b in transforms]
    return ss.Pair({"user": user, "prior": prior, "candidates": candidates, "apart_m": apart,
                    "prior_positions": [list(p) for p in POINTS], "plain_right": plain_right,
                    "accepted": None, "wrong_merge": False})


# World poses of three maps; a pair's true transform is user_from_prior.
WORLD_FROM = {"a": (0.3, 1.0, 2.0), "b": (-1.2, -3.0, 0.5), "c": (2.5, 4.0, -1.0)}


def judged(pairs, decision):
    return ss.count(pairs, lambda p: decision[(p.user, p.prior)])


def truth(user, prior):
    return fs.compose(fs.inverse(WORLD_FROM[user]), WORLD_FROM[prior])


def turned(transform):
    """A quarter turn about the user frame's origin: the symmetric candidate."""
    return fs.compose((math.pi / 2, 0.0, 0.0), transform)


def strong(user, prior):
    # Passes the merger's rule: 20 agreeing informative hexagons, the turned
    # candidate 0 (a lead of 20).
    return pair(user, prior, [candidate(truth(user, prior), True, 20),
                              candidate(turned(truth(user, prior)), False, 0)], True)


class TransformTest(unittest.TestCase):
    def test_compose_applies_right_to_left_and_inverse_undoes(self):
        a, b = (0.7, 1.0, -2.0), (-2.0, 0.5, 3.0)
        for p in POINTS:
            left = fs.apply(fs.compose(a, b), p)
            right = fs.apply(a, fs.apply(b, p))
            self.assertAlmostEqual(left[0], right[0])
            self.assertAlmostEqual(left[1], right[1])
        self.assertLess(fs.apart(fs.compose(a, fs.inverse(a)), (0.0, 0.0, 0.0), POINTS), 1e-12)

    def test_apart_is_the_largest_displacement(self):
        self.assertAlmostEqual(fs.apart((0.0, 1.0, 0.0), (0.0, 0.0, 0.0), POINTS), 1.0)
        # A half turn about the origin moves (5, 5) farthest: 2 * |(5, 5)|.
        self.assertAlmostEqual(fs.apart((math.pi, 0.0, 0.0), (0.0, 0.0, 0.0), POINTS),
                               2 * math.hypot(5.0, 5.0))


class FleetRuleTest(unittest.TestCase):
    def row(self, ac_candidates, ac_plain_right):
        return [strong("a", "b"), strong("b", "c"), pair("a", "c", ac_candidates, ac_plain_right)]

    def test_the_base_rule_alone_refuses_the_weak_pair(self):
        pairs = self.row([candidate(turned(truth("a", "c")), False, 2),
                          candidate(truth("a", "c"), True, 2)], False)
        decision = {(p.user, p.prior): ss.scored(p, **ss.MERGER[2]) for p in pairs}
        self.assertEqual(decision, {("a", "b"): 0, ("b", "c"): 0, ("a", "c"): None})
        self.assertEqual(judged(pairs, decision), (3, 3, 0, 0))

    def test_a_composition_rescues_the_right_candidate_of_a_refused_pair(self):
        # The turned candidate comes first (the plain method is wrong); the
        # composition a <- b <- c places c where the second candidate does.
        pairs = self.row([candidate(turned(truth("a", "c")), False, 2),
                          candidate(truth("a", "c"), True, 2)], False)
        decision = fs.fleet(pairs, tol=1.5, paths=1, min_common=0, v=1.0)
        self.assertEqual(decision[("a", "c")], 1)
        self.assertEqual(judged(pairs, decision), (3, 3, 0, 0))
        # Two compositions asked for, one third map: no rescue.
        self.assertIsNone(fs.fleet(pairs, tol=1.5, paths=2, min_common=0, v=1.0)[("a", "c")])

    def test_no_candidate_near_the_composition_is_no_rescue(self):
        pairs = self.row([candidate(turned(truth("a", "c")), False, 2)], False)
        self.assertIsNone(fs.fleet(pairs, tol=1.5, paths=1, min_common=0, v=1.0)[("a", "c")])

    def test_the_weak_check_of_its_own_still_applies(self):
        pairs = self.row([candidate(truth("a", "c"), True, 2, marked=2)], True)
        self.assertIsNone(fs.fleet(pairs, tol=1.5, paths=1, min_common=0, v=0.2)[("a", "c")])
        self.assertEqual(fs.fleet(pairs, tol=1.5, paths=1, min_common=0, v=1.0)[("a", "c")], 0)

    def test_veto_refuses_a_merge_the_fleet_places_elsewhere(self):
        # a-c passes the merger's rule on its turned candidate; a <- b <- c
        # places c where the right one is.
        pairs = self.row([candidate(turned(truth("a", "c")), False, 20),
                          candidate(truth("a", "c"), True, 0)], False)
        self.assertEqual(fs.fleet(pairs, paths=1, rescue=False)[("a", "c")], 0)
        vetoed = fs.fleet(pairs, tol=1.5, paths=1, veto=True, rescue=False)
        self.assertIsNone(vetoed[("a", "c")])
        # In a triangle the veto cannot tell which edge is wrong: a-b is
        # refused too, since a <- c <- b through the wrong a-c places b where
        # a-b's turned candidate does. b <- a <- c places c where no candidate
        # of b-c does, which counts for nothing: b-c stays.
        self.assertEqual(vetoed, {("a", "b"): None, ("b", "c"): 0, ("a", "c"): None})
        self.assertEqual(judged(pairs, vetoed), (2, 3, 0, 0))

    def test_a_closed_triangle_of_weak_candidates_is_accepted(self):
        weak = lambda u, p: pair(u, p, [candidate(truth(u, p), True, 3)], True)
        pairs = [weak("a", "b"), weak("b", "c"), weak("a", "c")]
        self.assertEqual(set(fs.fleet(pairs, tol=1.5, paths=2, min_common=0).values()), {None})
        decision = fs.fleet(pairs, tol=1.5, paths=2, min_common=0, confirm=3)
        self.assertEqual(set(decision.values()), {0})


class ListEvidenceTest(unittest.TestCase):
    def test_counts_right_candidates_and_agreeing_ones(self):
        # a-b: right first (20 agreeing); b-c: right second, behind a turned
        # one with 5 agreeing; a-c: no right candidate listed.
        pairs = [strong("a", "b"),
                 pair("b", "c", [candidate(turned(truth("b", "c")), False, 5),
                                 candidate(truth("b", "c"), True, 4)], False),
                 pair("a", "c", [candidate(turned(truth("a", "c")), False, 1)], False)]
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            fs.list_evidence({"train": {"room seed 1": {"NT = 3": pairs}}, "check": {}})
        # 3 pairs, 1 plain right, 2 with a right candidate listed; >= 4
        # agreeing: 20, 5, 4 (2 right); >= 6: 20 (right).
        self.assertIn("| room | NT = 3 | 3 | 1 | 2 | 3 (2) | 1 (1) |", out.getvalue())


class CheckSetTest(unittest.TestCase):
    def test_a_rule_chosen_on_the_train_set_is_replayed_on_the_check_set(self):
        # A weak pair (plain method wrong) whose turned candidate agrees more
        # than the right one, and a strong pair (plain method right).
        weak = pair("a", "b", [candidate(truth("a", "b"), True, 2),
                               candidate(turned(truth("a", "b")), False, 3)], False)
        check = {"room seed 4": {"NT = 3": [weak, strong("a", "c")]}}
        # The merger's rule refuses the weak pair (a success: the plain
        # method was wrong) and merges the strong one.
        self.assertEqual(ss.check_cell(check, ss.MERGER[1], ss.MERGER[2]),
                         " 2 (100.00 %) (0, 0) |")
        # A rule that takes the best score with no minimum and no margin
        # merges the weak pair's turned candidate: a wrong merge, placed wrong.
        loose = {"w": 1.0, "smin": 1, "margin": 0, "delta": None, "gamma": 0, "v": 1.0,
                 "clear": True, "of_all": False}
        self.assertEqual(ss.check_cell(check, ss.scored, loose), " 1 (50.00 %) (1, 1) |")
        # Without a check set, no cell.
        self.assertEqual(ss.check_cell({}, ss.MERGER[1], ss.MERGER[2]), "")


class ThesisRowsTest(unittest.TestCase):
    def test_the_thesis_rows_come_from_the_rooms_table(self):
        with tempfile.TemporaryDirectory() as tmp:
            for scene, thesis in (("office_floor", "1,2"), ("symmetric_room", "40,80")):
                os.makedirs(os.path.join(tmp, scene))
                with open(os.path.join(tmp, scene, "table_4_1.csv"), "w") as f:
                    f.write("method,hex_side_m,check_stage,successful,unsuccessful,total,"
                            "success_rate,wrong_merges,excluded,thesis_successful,"
                            "thesis_total\n")
                    f.write(f'"NT = 3 + Check stage",1,true,1,1,2,0.5,1,0,{thesis}\n')
                    f.write(f'"NT = 3 + Check stage",2,true,1,1,2,0.5,1,0,1,1\n')
                    f.write(f'"NT = 3",1,false,1,1,2,0.5,1,0,1,4\n')
            args = [f"train:{scene} seed 1={os.path.join(tmp, scene)}"
                    for scene in ("office_floor", "symmetric_room")]
            # The room's check-stage row at 1 m; not the office's, not 2 m's.
            self.assertEqual(fs.thesis_percents(args), {"NT = 3 + Check stage": 50.0})
            self.assertEqual(fs.thesis_percents(args[:1]), {})


if __name__ == "__main__":
    unittest.main()
