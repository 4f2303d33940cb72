#!/usr/bin/env python3
"""scripts/posterior_study.py on hand-made pairs: placements group the
candidates that are not elsewhere of each other, the posterior accepts a
right placement whose visibility outweighs its rivals' and refuses one
that a symmetric rival (or "none listed") explains as well, unclear
candidates do not count, and the rates are the marked shares of right and
wrong candidates."""

import math
import os
import sys
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..",
                                "scripts"))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import posterior_study as ps  # noqa: E402
from fleet_study_test import candidate, pair, truth, turned  # noqa: E402

RATES = {"e_r": 0.1, "e_w": 0.45}


class PosteriorTest(unittest.TestCase):
    def test_candidates_close_together_are_one_placement(self):
        right = truth("a", "b")
        nudged = (right[0] + 0.001, right[1] + 0.01, right[2])
        p = pair("a", "b", [candidate(right, True, 3), candidate(turned(right), False, 3),
                            candidate(nudged, True, 2)], True)
        self.assertEqual(ps.placements(p), [0, 1, 0])

    def test_strong_evidence_against_a_rival_is_accepted(self):
        right = truth("a", "b")
        p = pair("a", "b", [candidate(turned(right), False, 4, marked=3),
                            candidate(right, True, 12)], False)
        self.assertEqual(ps.posterior(p, tau=0.99, **RATES), 1)
        # Its posterior, by hand: weights exp(12 la) and exp(4 la + 3 lm), and 1 for none.
        la, lm = math.log(0.9 / 0.55), math.log(0.1 / 0.45)
        post = math.exp(12 * la) / (math.exp(12 * la) + math.exp(4 * la + 3 * lm) + 1.0)
        self.assertGreater(post, 0.99)
        self.assertIsNone(ps.posterior(p, tau=0.999999, **RATES))

    def test_a_symmetric_rival_or_no_evidence_is_refused(self):
        right = truth("a", "b")
        # As much evidence for the quarter turn as for the right placement.
        even = pair("a", "b", [candidate(right, True, 6), candidate(turned(right), False, 6)], True)
        self.assertIsNone(ps.posterior(even, tau=0.6, **RATES))
        # One placement, no hexagon compared: "none listed" weighs as much.
        bare = pair("a", "b", [candidate(right, True, 0)], True)
        bare.candidates[0]["compared"] = 0
        self.assertIsNone(ps.posterior(bare, tau=0.6, none=1.0, **RATES))
        # More associations elsewhere count against a placement (beta).
        # More associations elsewhere count against a placement (beta): with
        # as much visibility for both, the one that associates more wins.
        fewer = pair("a", "b", [candidate(right, True, 6, associations=3),
                                candidate(turned(right), False, 6, associations=5)], False)
        self.assertEqual(ps.posterior(fewer, beta=4.0, tau=0.9, **RATES), 1)
        self.assertIsNone(ps.posterior(fewer, beta=0.0, tau=0.6, **RATES))

    def test_unclear_candidates_do_not_count(self):
        right = truth("a", "b")
        p = pair("a", "b", [candidate(right, True, 12)], True)
        self.assertEqual(ps.posterior(p, tau=0.9, **RATES), 0)
        p.candidates[0]["unclear"] = True
        self.assertIsNone(ps.posterior(p, tau=0.9, **RATES))

    def test_rates_are_the_marked_shares_of_right_and_wrong_candidates(self):
        right = truth("a", "b")
        p = pair("a", "b", [candidate(right, True, 9, marked=1),
                            candidate(turned(right), False, 6, marked=4)], True)
        data = {"room seed 1": {"Rotation + Check stage": [p]}}
        self.assertEqual(ps.rates(data), (0.1, 0.4))
        self.assertEqual(ps.evidence(data)[("room", True)], [1, 10, 1])


if __name__ == "__main__":
    unittest.main()
