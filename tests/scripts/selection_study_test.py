#!/usr/bin/env python3
"""scripts/selection_study.py reads the rules it replays for the shipped
matching configs from the configs themselves (rule_of_config): hand-made
config files, and the refusals that name the file, field and value; and it
finds the best rule of each scene (best_per_scene) on hand-made counts.
scripts/ray_selection_study.py replays the rays' config with its observed
overlap and sums the room's walks on hand-made counts."""

import os
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..",
                                "scripts"))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import ray_selection_study as rs  # noqa: E402
import selection_study as ss  # noqa: E402
from fleet_study_test import candidate, pair  # noqa: E402

MERGER_LIKE = """# a comment
association_distance_m: 2.0
accept_first_without_overlap: false
min_common_cells: 3
informative_by_base_rate: true
v_threshold: 1.0
outsupported_distance_m: 2.0
association_margin: 1.5
duplicate_distance_m: 3.0
selection: CANDIDATE_SELECTION_SEPARATED
separation_among_passing: true
separation_marked_weight: 2.5
separation_min_score: 4.0
separation_margin: 5.0  # trailing comment
separation_distance_m: 2.0
"""


class RuleOfConfigTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.TemporaryDirectory()
        self.addCleanup(self.dir.cleanup)

    def rule(self, text):
        path = os.path.join(self.dir.name, "matching-x.txtpb")
        with open(path, "w") as f:
            f.write(text)
        return ss.rule_of_config(path)

    def refused(self, text):
        with self.assertRaises(SystemExit) as e:
            self.rule(text)
        return str(e.exception.code)

    def test_fields_become_the_scored_rules_parameters(self):
        self.assertEqual(self.rule(MERGER_LIKE),
                         {"w": 2.5, "smin": 4, "margin": 5, "delta": 1, "gamma": 0, "v": 1.0,
                          "clear": True, "of_all": False})
        # Integral scores print as the grid prints them ("smin 4", not 4.0).
        self.assertIsInstance(self.rule(MERGER_LIKE)["smin"], int)
        # Without the unclear-association fields, unclear candidates pass;
        # without the outsupported rule, delta is off; the whole list's best
        # must pass when the selection is not among the passing.
        text = (MERGER_LIKE.replace("association_margin: 1.5\n", "")
                .replace("duplicate_distance_m: 3.0\n", "")
                .replace("outsupported_distance_m: 2.0\n", "")
                .replace("separation_among_passing: true", "separation_among_passing: false"))
        rule = self.rule(text)
        self.assertFalse(rule["clear"])
        self.assertIsNone(rule["delta"])
        self.assertTrue(rule["of_all"])
        # separation_association_slack is the rivals' gamma.
        self.assertEqual(self.rule(MERGER_LIKE + "separation_association_slack: 99\n")["gamma"], 99)

    def test_a_rule_the_candidates_cannot_replay_is_refused_by_field_and_value(self):
        self.assertIn("matching-x.txtpb: min_common_cells: 4 differs from the recorded "
                      "candidates' 3",
                      self.refused(MERGER_LIKE.replace("min_common_cells: 3",
                                                       "min_common_cells: 4")))
        self.assertIn("selection: CANDIDATE_SELECTION_FIRST is not the separated selection",
                      self.refused(MERGER_LIKE.replace("CANDIDATE_SELECTION_SEPARATED",
                                                       "CANDIDATE_SELECTION_FIRST")))
        self.assertIn("association_margin: 2.0 differs from the recorded candidates' 1.5",
                      self.refused(MERGER_LIKE.replace("association_margin: 1.5",
                                                       "association_margin: 2.0")))
        self.assertIn("area_weighted_move: true is not a field the replay knows",
                      self.refused(MERGER_LIKE + "area_weighted_move: true\n"))
        self.assertIn("separation_margin: (unset) is needed to replay the rule",
                      self.refused(MERGER_LIKE.replace("separation_margin: 5.0  # trailing "
                                                       "comment\n", "")))
        self.assertIn("separation_margin: 'five' is not a number",
                      self.refused(MERGER_LIKE.replace("separation_margin: 5.0",
                                                       "separation_margin: five")))
        self.assertIn("expected 'field: value', not 'separation_margin'",
                      self.refused(MERGER_LIKE.replace("separation_margin: 5.0",
                                                       "separation_margin")))

    def test_the_shipped_rules_are_read_from_their_configs(self):
        here = os.path.dirname(os.path.abspath(__file__))
        config = os.path.join(here, "..", "..", "config")
        for name, (label, rule, params) in (("regularized", ss.MERGER),
                                            ("separated-clear", ss.SEPARATED_CLEAR)):
            self.assertTrue(label.startswith(f"config/matching-{name}.txtpb ("))
            self.assertIs(rule, ss.scored)
            self.assertEqual(params,
                             ss.rule_of_config(os.path.join(config, f"matching-{name}.txtpb")))


class RaysTest(unittest.TestCase):
    RIGHT = (0.0, 0.0, 0.0)
    ELSEWHERE = (1.5707963, 0.0, 0.0)

    def test_the_rays_config_is_read_with_the_rays_recorded_fields_only(self):
        here = os.path.dirname(os.path.abspath(__file__))
        path = os.path.join(here, "..", "..", "config", "matching-rays-observed.txtpb")
        self.assertEqual(ss.rule_of_config(path, rs.RECORDED),
                         {"w": 2.0, "smin": 4, "margin": 5, "delta": 1, "gamma": 99, "v": 1.0,
                          "clear": True, "of_all": False, "min_obs": 3})
        # The informative recordings know no rays.
        with self.assertRaises(SystemExit) as e:
            ss.rule_of_config(path)
        self.assertIn("ray_not_seen_only: true is not a field the replay knows",
                      str(e.exception.code))
        # Rays recorded at another reach are not these candidates.
        with self.assertRaises(SystemExit) as e:
            ss.rule_of_config(path, dict(rs.RECORDED, ray_reach_m="2.0"))
        self.assertIn("ray_reach_m: 3.0 differs from the recorded candidates' 2.0",
                      str(e.exception.code))

    def test_the_observed_overlap_refuses_a_candidate_the_rays_made_an_overlap_for(self):
        right = candidate(self.RIGHT, True, 8, associations=4)
        right["observed"] = 2
        p = pair("a", "b", [right, candidate(self.ELSEWHERE, False, 0, associations=4)], True)
        p.candidates[1]["observed"] = 2
        params = dict(ss.MERGER[2], gamma=99)
        self.assertEqual(ss.scored(p, **params), 0)
        self.assertEqual(ss.scored(p, **params, min_obs=2), 0)
        self.assertIsNone(ss.scored(p, **params, min_obs=3))

    def test_the_walks_rows_and_the_admitted_rules(self):
        nt3, nt4 = rs.ROWS
        per = {("symmetric_room seed 1", nt3): (7, 10, 0, 0),
               ("symmetric_room seed 2", nt3): (8, 10, 0, 0),
               ("symmetric_room seed 1", nt4): (5, 9, 0, 0),
               ("symmetric_room seed 1", "Rotation + Check stage"): (1, 10, 0, 0),
               ("office_floor seed 1", nt3): (3, 6, 2, 0)}
        self.assertEqual(rs.walks_rows(per), [(15, 20), (5, 9)])
        self.assertTrue(rs.admissible(per, 2))
        self.assertFalse(rs.admissible(per, 1))  # 2 wrong merges on the office floor
        placed_wrong = dict(per)
        placed_wrong[("office_floor seed 1", nt3)] = (3, 6, 1, 1)
        self.assertFalse(rs.admissible(placed_wrong, 10))
        walks_wrong = dict(per)
        walks_wrong[("symmetric_room seed 2", nt3)] = (8, 10, 1, 0)
        self.assertFalse(rs.admissible(walks_wrong, 10))
        self.assertEqual(rs.describe_set(["room seed 1", "office seed 1", "room seed 2",
                                          "room seed 3"]), "room, office; seeds 1–3")
        self.assertEqual(rs.describe_set(["room seed 8", "room seed 10"]), "room; seeds 8, 10")
        self.assertEqual(rs.describe_set([]), "none")


class BestPerSceneTest(unittest.TestCase):
    def test_counts_sum_per_scene_and_the_best_has_no_wrong_merge_there(self):
        def result(name, per):
            return (name, None, {}, None, per)
        def counts(room1, room2, office):
            return {("room seed 1", "NT 3"): room1, ("room seed 2", "NT 3"): room2,
                    ("office seed 1", "NT 3"): office}
        a = result("a", counts((5, 10, 0, 0), (4, 10, 1, 1), (6, 8, 0, 0)))
        b = result("b", counts((6, 10, 0, 0), (6, 10, 0, 0), (7, 8, 2, 0)))
        c = result("c", counts((6, 10, 0, 0), (6, 10, 0, 0), (5, 8, 0, 0)))
        self.assertEqual(ss.scene_counts(a[4]), {"room": [9, 20, 1, 1], "office": [6, 8, 0, 0]})
        best = ss.best_per_scene([a, b, c])
        # room: a merges wrongly there; b and c tie, the earlier wins.
        self.assertEqual(best["room"][0][0], "b")
        self.assertEqual(best["room"][1]["office"], [7, 8, 2, 0])
        # office: b merges wrongly there; a beats c.
        self.assertEqual(best["office"][0][0], "a")
        self.assertEqual(ss.best_per_scene([b]), {"room": (b, ss.scene_counts(b[4]))})
        # Everywhere: b merges wrongly on office and a on room; c alone is left.
        everywhere = ss.best_per_scene([a, b, c], everywhere=True)
        self.assertEqual({scene: r[0][0] for scene, r in everywhere.items()},
                         {"room": "c", "office": "c"})


class LoosenedTest(unittest.TestCase):
    # The right candidate has 2 agreeing informative hexagons: below the
    # merger's least score 4, above a loosened least score of 1.
    RIGHT = (0.0, 0.0, 0.0)
    ELSEWHERE = (1.5707963, 0.0, 0.0)  # a quarter turn: far on every point

    def test_taken_only_where_no_rival_elsewhere_associates_as_many(self):
        loose = dict(ss.MERGER[2], w=1.0, smin=1)
        alone = pair("a", "b", [candidate(self.RIGHT, True, 2, associations=4),
                                candidate(self.ELSEWHERE, False, 0, associations=3)], True)
        self.assertIsNone(ss.scored(alone, **ss.MERGER[2]))
        self.assertEqual(ss.loosened(alone, loose), 0)
        # With gamma 1 the rival of 3 associations counts: the merger decides.
        self.assertIsNone(ss.loosened(alone, loose, gamma_r=1))
        rival = pair("a", "b", [candidate(self.RIGHT, True, 2, associations=4),
                                candidate(self.ELSEWHERE, False, 0, associations=4)], True)
        self.assertIsNone(ss.loosened(rival, loose))
        # Where the merger's rule takes a candidate, so does the loosened one.
        strong = pair("a", "b", [candidate(self.RIGHT, True, 20, associations=4),
                                 candidate(self.ELSEWHERE, False, 0, associations=4)], True)
        self.assertEqual(ss.loosened(strong, loose), 0)


class ConstellationTest(unittest.TestCase):
    # The room's kind: a centre and four points a quarter turn apart.
    SQUARE = ((0.0, 0.0), (5.0, 0.0), (0.0, 5.0), (-5.0, 0.0), (0.0, -5.0))
    # No rigid move maps three of these near three of them.
    IRREGULAR = ((0.0, 0.0), (3.0, 0.0), (0.0, 8.0), (12.0, 5.0), (-6.0, -10.0))

    def test_a_constellation_that_repeats_under_a_rigid_move(self):
        self.assertTrue(ss.repeats(self.SQUARE, 1.0))
        self.assertFalse(ss.repeats(self.IRREGULAR, 0.6))
        # Three points of five is the least: two alone never count.
        self.assertFalse(ss.repeats(((0.0, 0.0), (4.0, 0.0)), 0.0))

    def test_the_merger_decides_where_the_prior_repeats(self):
        loose = dict(ss.MERGER[2], w=1.0, smin=1)
        weak = pair("a", "b", [candidate((0.0, 0.0, 0.0), True, 2),
                               candidate((1.5707963, 0.0, 0.0), False, 0, associations=3)], True)
        weak.positions = list(self.SQUARE)
        self.assertIsNone(ss.constellation(weak, loose, 0.6))
        weak.positions = list(self.IRREGULAR)
        self.assertEqual(ss.constellation(weak, loose, 0.6), 0)


if __name__ == "__main__":
    unittest.main()
