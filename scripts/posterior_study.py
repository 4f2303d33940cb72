#!/usr/bin/env python3
"""A posterior over the listed placements, replayed on recorded candidates.

The issue's idea "a statistical test on the counters instead of a fixed
H_threshold", made comparative: instead of testing each candidate alone,
weigh every placement the plain method lists against the others and
against "none of them is right".

Per pair (the candidates.jsonl of `fleetmap eval --candidates`, as
scripts/selection_study.py reads them): the listed candidates are grouped
into placements (no prior transmitter more than 2 m apart, as the
separated selection measures "elsewhere"). Evidence of a candidate: its
agreeing informative hexagons a and its marked ones m (eq. 3.16). Each
such comparison disagrees with probability e_r under the right placement
and e_w under a wrong one, so the likelihood ratio of right against wrong
is ((1 - e_r) / (1 - e_w))^a (e_r / e_w)^m; e_r and e_w are the shares of
marked comparisons among right and wrong candidates of the train set (two
numbers fitted once, `rates`), and a placement's prior weight is
exp(beta * (associations - the most any candidate of the pair has)). A
placement's weight is its best candidate's; "none listed" weighs `none`.
The rule accepts the best candidate of the heaviest placement when its
posterior reaches tau, its associations are clear and it compares at least
3 hexagons. A grid over beta, tau, none and a scale of e_r is replayed on
the train set; the rule with the most successes and no wrong merge there
is replayed on the check set, per scene beside the merger's rule.

Also written: how much evidence the maps hold per candidate (the mean
number of comparisons, and the marked share, of right and of wrong
candidates per scene), which bounds what any rule that weighs it can do.

  posterior_study.py train:LABEL=DIR ... [check:LABEL=DIR ...]

Only the Python standard library is used; Markdown to stdout
(docs/evaluation/posterior_study.md, made by scripts/run-selection-study.sh).
"""

import math
import sys

import eval_tables
import selection_study as ss


def placements(pair):
    """Per candidate, the index of its placement (candidates not elsewhere
    of the first of their group share it)."""
    n = len(pair.candidates)
    group = [-1] * n
    k = 0
    for i in range(n):
        if group[i] >= 0:
            continue
        group[i] = k
        for j in range(i + 1, n):
            if group[j] < 0 and not pair.far[i][j]:
                group[j] = k
        k += 1
    return group


def evidence(data):
    """{(scene, right): [marked, comparisons, candidates]} over data."""
    out = {}
    for label, rows in data.items():
        scene = label.rsplit(" seed ", 1)[0]
        for pairs in rows.values():
            for p in pairs:
                for c in p.candidates:
                    cell = out.setdefault((scene, bool(c["right"])), [0, 0, 0])
                    cell[0] += c["marked"]
                    cell[1] += c["informative"] + c["marked"]
                    cell[2] += 1
    return out


def rates(data):
    """(e_r, e_w): the marked share of the comparisons of right and of wrong
    candidates over every scene of data."""
    marked = {True: 0, False: 0}
    compared = {True: 0, False: 0}
    for (scene, right), (m, n, _) in evidence(data).items():
        marked[right] += m
        compared[right] += n
    if not compared[True] or not compared[False]:
        sys.exit("posterior_study.py: the train set needs right and wrong candidates")
    return marked[True] / compared[True], marked[False] / compared[False]


def posterior(pair, e_r, e_w, beta=1.0, none=1.0, tau=0.99, min_common=ss.MIN_COMMON):
    """The candidate the rule accepts, or None; see the module docstring."""
    log_agree = math.log((1.0 - e_r) / (1.0 - e_w))
    log_marked = math.log(e_r / e_w)
    group = placements(pair)
    most = max(c["associations"] for c in pair.candidates)
    best = {}  # placement -> (log weight, candidate)
    for i, c in enumerate(pair.candidates):
        if c["unclear"]:
            continue
        weight = beta * (c["associations"] - most)
        if c["compared"] >= min_common:
            weight += log_agree * c["informative"] + log_marked * c["marked"]
        if group[i] not in best or weight > best[group[i]][0]:
            best[group[i]] = (weight, i)
    if not best:
        return None
    top, chosen = max(best.values())
    total = sum(math.exp(w - top) for w, _ in best.values()) + none * math.exp(-top)
    if 1.0 / total >= tau and pair.candidates[chosen]["compared"] >= min_common:
        return chosen
    return None


def pct(ok, n):
    return f"{eval_tables.percent(ok, n):.1f} %" if n else "-"


def cells(counts, scenes):
    return " | ".join(f"{pct(counts[s][0], counts[s][1])} ({counts[s][2]}, {counts[s][3]})"
                      for s in scenes)


def main(argv):
    sets = ss.load_sets(argv, "posterior_study.py")
    train, check = sets["train"], sets["check"]
    e_r, e_w = rates(train)
    print("# A posterior over the listed placements, replayed on recorded candidates\n")
    print("Made by `scripts/run-selection-study.sh` (the same recorded candidates as "
          "selection_study.md), then `scripts/posterior_study.py`; the rule is in its "
          "docstring. Counted as there: the four check-stage rows at 1 m, successes by the "
          "criterion of 4.2, wrong merges, and those placed wrong.\n")
    print(f"## The evidence per candidate, train set ({', '.join(train)})\n")
    print("Comparisons: agreeing informative plus marked hexagons of a candidate (per "
          "transmitter); marked share: the marked among them.\n")
    print("| Scene | Right candidates | Comparisons per right candidate | Marked share, right | "
          "Wrong candidates | Comparisons per wrong candidate | Marked share, wrong | "
          "Evidence of one comparison (nats, agreeing / marked) |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    ev = evidence(train)
    for scene in sorted({s for s, _ in ev}):
        r, w = ev.get((scene, True), [0, 0, 0]), ev.get((scene, False), [0, 0, 0])
        er_s = r[0] / r[1] if r[1] else float("nan")
        ew_s = w[0] / w[1] if w[1] else float("nan")
        nats = (f"{math.log((1 - er_s) / (1 - ew_s)):+.2f} / {math.log(er_s / ew_s):+.2f}"
                if 0 < er_s < 1 and 0 < ew_s < 1 else "-")
        print(f"| {scene} | {r[2]} | {r[1] / max(r[2], 1):.2f} | {er_s:.3f} | {w[2]} | "
              f"{w[1] / max(w[2], 1):.2f} | {ew_s:.3f} | {nats} |")
    print(f"\nOver every scene: e_r = {e_r:.3f}, e_w = {e_w:.3f} (the rule's rates).\n")

    results = []
    for p in ss.grid(beta=[0.0, 0.5, 1.0, 2.0, 4.0], tau=[0.9, 0.95, 0.99, 0.999],
                     none=[0.1, 1.0, 10.0], scale=[0.5, 1.0]):
        params = {"e_r": e_r * p["scale"], "e_w": e_w, "beta": p["beta"], "none": p["none"],
                  "tau": p["tau"]}
        results.append((p, params) + ss.total(train, posterior, **params))
    clean = [r for r in results if r[2][2] == 0]
    print(f"## The grid on the train set\n\n{len(results)} rules (beta, tau, none, e_r times "
          f"0.5 or 1); {len(clean)} merge no pair of the train set wrongly.\n")
    merger_train = ss.total(train, ss.MERGER[1], **ss.MERGER[2])
    scenes = list(ss.scene_counts(merger_train[1]))
    shown = [(ss.MERGER[0], ss.MERGER[1], ss.MERGER[2])]
    # The most successes with no wrong merge on the train set: of the whole
    # grid, and with the fitted rates as they are.
    for among, why in ((clean, "of the grid"),
                       ([r for r in clean if r[0]["scale"] == 1.0], "with e_r as fitted")):
        if not among:
            continue
        best = max(among, key=lambda r: (r[2][0], -r[2][3]))
        p = best[0]
        shown.append((f"posterior: beta {p['beta']:g}, tau {p['tau']:g}, none {p['none']:g}, "
                      f"e_r x {p['scale']:g} (the most successes with no wrong merge on the "
                      f"train set, {why})", posterior, best[1]))
    for which, data in (("train", train), ("check", check)):
        if not data:
            continue
        print(f"### {which.capitalize()} set: {', '.join(data)}\n")
        print("Per scene over the set's seeds: success rate (wrong merges, placed wrong); then "
              "the set's total.\n")
        print("| Rule | " + " | ".join(scenes) + " | All |")
        print("|---|" + "---:|" * (len(scenes) + 1))
        for name, rule, params in shown:
            t, per = ss.total(data, rule, **params)
            print(f"| {name} | {cells(ss.scene_counts(per), scenes)} | "
                  f"{pct(t[0], t[1])} ({t[2]}, {t[3]}) |")
        print()


if __name__ == "__main__":
    main(sys.argv[1:])
