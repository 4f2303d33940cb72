#!/usr/bin/env python3
"""The separated selection's parameters replayed on candidates recorded with
the rays (config/matching-rays-observed.txtpb).

Reads the candidates.jsonl files that `fleetmap eval --config
config/matching-rays-observed.txtpb --candidates` writes, checks that the
config's own rule replayed (scripts/selection_study.py's scored rule, read
from the file by rule_of_config) picks on every pair the candidate the
check stage accepted, then replays a grid of the scored rule's parameters
(marked weight w, least score smin, margin, rivals' slack gamma, observed
overlap min_obs, V_threshold v) on the train set and replays the rules it
chooses on the check set, which they were not chosen on. The recorded
evidence (informative, marked, compared, observed hexagons per candidate)
is the rays' at 3 m, so the rays themselves are fixed; only the selection
varies. Counted as in selection_study.py: the four check-stage rows at 1 m,
successes by the criterion of thesis 4.2, wrong merges, those placed wrong.
Writes Markdown to stdout (docs/evaluation/ray_selection_study.md, made by
scripts/run-ray-selection-study.sh). Only the Python standard library.

  ray_selection_study.py train:LABEL=DIR ... [check:LABEL=DIR ...]

LABEL is "SCENE seed N"; the room's walks are the scene symmetric_room.
"""

import os
import sys

import selection_study as ss

CONFIG = os.path.join(ss.HERE, "..", "config", "matching-rays-observed.txtpb")
# What the recorded candidates fix: the informative options' fields and the
# rays' (config/matching-rays-observed.txtpb has them).
RECORDED = dict(ss.RECORDED, ray_reach_m="3.0", ray_not_seen_only="true")
WALKS = "symmetric_room"
ROWS = ("Standard, NT = 3 + Check stage", "Standard, NT = 4 + Check stage")
GRID = dict(w=[1.0, 2.0, 3.0], smin=[2, 3, 4, 5, 6], margin=[2, 3, 4, 5, 6], gamma=[0, 1, 99],
            min_obs=[0, 2, 3, 4, 5], v=[0.2, 1.0])
FIXED = dict(delta=1, clear=True, of_all=False)  # as the config: not outsupported, clear,
                                                 # the highest of the passing candidates


def walks_rows(per):
    """(successes, pairs) of the room's walks, NT = 3 and NT = 4, summed over
    the seeds of per ({(label, configuration): counts})."""
    out = []
    for conf in ROWS:
        cells = [c for (label, cf), c in per.items()
                 if cf == conf and label.rsplit(" seed ", 1)[0] == WALKS]
        out.append((sum(c[0] for c in cells), sum(c[1] for c in cells)))
    return out


def admissible(per, wrong_budget):
    """No wrong merge on the room's walks, none placed wrong on any scene, at
    most wrong_budget wrong merges in all."""
    counts = ss.scene_counts(per)
    return (counts.get(WALKS, [0, 0, 0, 0])[2] == 0 and
            all(c[3] == 0 for c in counts.values()) and
            sum(c[2] for c in counts.values()) <= wrong_budget)


def describe_set(labels):
    """"SCENE, SCENE; seeds A-B" of labels "SCENE seed N"."""
    scenes, seeds = [], set()
    for label in labels:
        scene, _, seed = label.rpartition(" seed ")
        if scene not in scenes:
            scenes.append(scene)
        seeds.add(int(seed))
    if not seeds:
        return "none"
    span = (f"{min(seeds)}–{max(seeds)}" if len(seeds) == max(seeds) - min(seeds) + 1
            else ", ".join(str(s) for s in sorted(seeds)))
    return f"{', '.join(scenes)}; seeds {span}"


def rate(ok_n):
    return f"{100.0 * ok_n[0] / ok_n[1]:.1f} %" if ok_n[1] else "–"


def main(argv):
    sets = ss.load_sets(argv, "ray_selection_study.py")
    params = ss.rule_of_config(CONFIG, RECORDED)
    for data in sets.values():
        for label, rows in data.items():
            for conf, pairs in rows.items():
                for pair in pairs:
                    pick = ss.scored(pair, **params)
                    if pick != pair.accepted:
                        sys.exit(f"ray_selection_study.py: {label}, {conf}: "
                                 f"{os.path.basename(CONFIG)} replayed picks {pick}, the check "
                                 f"stage took {pair.accepted}")
    train, check = sets["train"], sets["check"]
    own = ss.total(train, ss.scored, **params)
    print("# The separated selection replayed on the rays' candidates\n")
    print("Made by `scripts/run-ray-selection-study.sh`: `fleetmap eval --config "
          "config/matching-rays-observed.txtpb --candidates` on every scene and seed, then "
          "`scripts/ray_selection_study.py`, which replays that config's rule and checks that it "
          "picks, on every pair, the candidate the check stage itself accepted (it does, on "
          f"{sum(len(p) for d in sets.values() for r in d.values() for p in r.values())} pairs), "
          "then replays a grid of the rule's parameters on the train set "
          f"({describe_set(train)}) and the rules it chooses on the check set "
          f"({describe_set(check)}). The recorded evidence is the rays' (the not-seen half "
          "at 3 m), so only the selection varies. Counted: the four check-stage rows at 1 m; "
          "successes by the criterion of 4.2, wrong merges, and those placed wrong (turned more "
          f"than {ss.PLACED_WRONG_DEG:g} degrees).\n")
    axes = "; ".join(f"{k} {', '.join(str(x) for x in v)}" for k, v in GRID.items())
    results = []
    for p in ss.grid(**GRID):
        p = dict(p, **FIXED)
        results.append((p,) + ss.total(train, ss.scored, **p))
    print(f"{len(results)} rules: the scored rule of selection_study.py with {axes} (the "
          "config's: w 2, smin 4, margin 5, gamma 99, min_obs 3, v 1), not outsupported, no "
          "unclear association, the highest score of the candidates that pass.\n")
    budget = own[0][2]
    chosen = [("the config's rule", params)]
    fits = [r for r in results if admissible(r[2], budget)]
    if fits:
        best = max(fits, key=lambda r: (r[1][0], -r[1][2]))
        chosen.append((f"most successes, at most {budget} wrong merges (the config's)", best[0]))
        best = max(fits, key=lambda r: (sum(ok for ok, _ in walks_rows(r[2])), r[1][0]))
        chosen.append((f"best walks NT = 3 and 4, at most {budget} wrong merges", best[0]))
    free = [r for r in results if admissible(r[2], 10 ** 9)]
    if free:
        best = max(free, key=lambda r: (sum(ok for ok, _ in walks_rows(r[2])), r[1][0]))
        chosen.append(("best walks NT = 3 and 4, wrong merges elsewhere unbounded", best[0]))
    print(f"Rules admitted: {len(fits)} of {len(results)} with no wrong merge on the room's "
          f"walks, none placed wrong on any scene and at most {budget} wrong merges on the train "
          f"set; {len(free)} without the last bound. The room's walks, NT = 3 and NT = 4 + check "
          "stage (thesis 78.43 % and 84.04 %), and every scene's four rows: successes (wrong "
          "merges, placed wrong).\n")
    print("| Chosen as | Rule | Walks NT = 3, train | NT = 4, train | Walks NT = 3, check | "
          "NT = 4, check | All scenes, train | All scenes, check |")
    print("|---|---|---:|---:|---:|---:|---:|---:|")
    for name, p in chosen:
        t = ss.total(train, ss.scored, **p)
        c = ss.total(check, ss.scored, **p) if check else None
        shown = {k: p[k] for k in GRID if k in p}
        walks_c = walks_rows(c[1]) if c else [(0, 0), (0, 0)]
        print(f"| {name} | {ss.describe('scored:', shown)} | "
              + " | ".join(rate(x) for x in walks_rows(t[1])) + " | "
              + " | ".join(rate(x) for x in walks_c) + " | "
              + f"{rate(t[0][:2])} ({t[0][2]}, {t[0][3]}) |"
              + (f" {rate(c[0][:2])} ({c[0][2]}, {c[0][3]}) |" if c else " |"))
    if check and free:
        # Every rule admitted on the train set, replayed on the check set.
        replayed = [(r, ss.total(check, ss.scored, **r[0])) for r in free]
        def highest(rows, k):
            return max((walks_rows(c[1])[k] for _, c in rows), key=lambda x: x[0] / x[1])
        fit_rows = [x for x in replayed if admissible(x[0][2], budget)]
        clean = [x for x in replayed if admissible(x[1][1], 10 ** 9)]
        print(f"\nOn the check set, the highest the room's walks reach among the {len(fit_rows)} "
              f"rules within the budget: NT = 3 {rate(highest(fit_rows, 0))}, NT = 4 "
              f"{rate(highest(fit_rows, 1))}; among all {len(replayed)} without the budget: "
              f"NT = 3 {rate(highest(replayed, 0))}, NT = 4 {rate(highest(replayed, 1))}, and "
              f"{len(replayed) - len(clean)} of them merge wrongly on the walks or place a merge "
              "wrong on the check set" + (f" (the rest reach NT = 3 {rate(highest(clean, 0))}, "
                                          f"NT = 4 {rate(highest(clean, 1))})" if clean else "")
              + ".")
    scenes = list(ss.scene_counts(own[1]))
    print("\nThe same rules per scene, train set: success rate (wrong merges, placed wrong); "
          "then the train set's and the check set's totals.\n")
    ss.print_rule_header(scenes)
    for name, p in chosen:
        ss.print_rule_row(name, train, check, ss.scored, p, scenes)


if __name__ == "__main__":
    main(sys.argv[1:])
