#!/usr/bin/env python3
"""Fleet consistency of transforms, replayed on recorded candidates.

The check stage decides each pair of maps alone. In a fleet a pair is not
alone: where maps a and k, and k and b, are merged, the composed transform
a<-k<-b says where b lies in a's frame, with no look at a and b's own
overlap. This script replays, on the candidates.jsonl files of
`fleetmap eval --candidates` (scripts/run-selection-study.sh makes them),
rules that use that evidence on top of the merger's own rule
(config/matching-regularized.txtpb, replayed by
scripts/selection_study.py's `scored`):

  base: the merger's rule decides every pair of a configuration (one scene,
      seed, hexagon size 1 m, method); its merges are the fleet's edges.
  rescue: a pair the base rule refused takes the candidate of its own list
      that at least `paths` compositions through third maps place within
      `tol` metres (the largest displacement over the prior's transmitters,
      as apart_m), if no composition places it elsewhere and the candidate
      passes a weaker check of its own: at least `min_common` compared
      hexagons, at most `v` of them marked (eq. 3.16), clear associations.
      Of several such candidates, the one that associates most, then the
      earlier.
  veto: a merged pair whose transform at least `paths` compositions place
      elsewhere, and none near, is refused.
  rounds: rescues and vetoes are decided on the edges of the round before;
      the next round uses the new edges (2: rescued edges carry further).

Only the pair's own candidates can be taken, so every decision is judged by
the criterion of thesis 4.2 as recorded (a merge succeeds if its candidate
is right, a refusal if the plain method was wrong). The truth is read only
to judge. Then it says what the plain method's lists hold (right
candidates, and candidates with 4 or 6 agreeing informative hexagons).
Only the Python standard library is used. Writes Markdown to stdout
(docs/evaluation/fleet_study.md).

  fleet_study.py train:LABEL=DIR ... [check:LABEL=DIR ...]
"""

import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import eval_tables  # noqa: E402
import selection_study as ss  # noqa: E402

THESIS_SCENE = "symmetric_room"  # the scene whose rows the thesis' stand beside


def compose(a, b):
    """a * b: the point p goes to a(b(p)). Transforms are (angle, x, y)."""
    ta, xa, ya = a
    tb, xb, yb = b
    c, s = math.cos(ta), math.sin(ta)
    return (math.remainder(ta + tb, 2 * math.pi), c * xb - s * yb + xa, s * xb + c * yb + ya)


def inverse(a):
    t, x, y = a
    c, s = math.cos(t), math.sin(t)
    return (-t, -(c * x + s * y), s * x - c * y)


def apply(a, p):
    t, x, y = a
    c, s = math.cos(t), math.sin(t)
    return (c * p[0] - s * p[1] + x, s * p[0] + c * p[1] + y)


def apart(a, b, points):
    """FarthestDisplacement: the largest |a p - b p| over points."""
    far = 0.0
    for p in points:
        pa, pb = apply(a, p), apply(b, p)
        far = max(far, math.hypot(pa[0] - pb[0], pa[1] - pb[1]))
    return far


_DISTANCES = {}  # (row, decision) -> {pair: [[apart to candidate i] per composition]}


def compositions(pairs, decision):
    """For each pair, how far every composition through a third map (over
    the edges the decision merged) places the prior from each candidate."""
    memo = (id(pairs), tuple(sorted(decision.items())))
    if memo in _DISTANCES:
        return _DISTANCES[memo]
    by_key = {(p.user, p.prior): p for p in pairs}
    names = sorted({n for key in by_key for n in key})
    edges = {key: by_key[key].transforms[d] for key, d in decision.items() if d is not None}

    def user_from(a, b):  # b's frame into a's, if the fleet has it
        if (a, b) in edges:
            return edges[(a, b)]
        if (b, a) in edges:
            return inverse(edges[(b, a)])
        return None

    out = {}
    for key, pair in by_key.items():
        a, b = key
        rows = []
        for k in names:
            if k in key:
                continue
            ak, kb = user_from(a, k), user_from(k, b)
            if ak is not None and kb is not None:
                q = compose(ak, kb)
                rows.append([apart(q, t, pair.positions) for t in pair.transforms])
        out[key] = rows
    _DISTANCES[memo] = out
    return out


_CONFIRMED = {}


def confirmed(pairs, decision, tol, least, min_common, v):
    """Pairs the decision refused whose one placement closes a triangle: a
    candidate i of (a, b) and candidates of (a, k) and (k, b), all scoring at
    least `least` (N_informative - N_marked) and passing the weak check, with
    a(k(b)) within tol of i. Every closing candidate of the pair must place
    the prior in one place; the one that associates most is taken."""
    memo = (id(pairs), tuple(sorted(decision.items())), tol, least, min_common, v)
    if memo in _CONFIRMED:
        return _CONFIRMED[memo]
    by_key = {(p.user, p.prior): p for p in pairs}
    names = sorted({n for key in by_key for n in key})
    good = {}
    for key, p in by_key.items():
        good[key] = [i for i, c in enumerate(p.candidates)
                     if c["informative"] - c["marked"] >= least and
                     p.passes(i, None, True, v, min_common)]

    def user_from(a, b):  # candidate transforms of b's frame into a's
        if (a, b) in by_key:
            return [by_key[(a, b)].transforms[i] for i in good[(a, b)]]
        if (b, a) in by_key:
            return [inverse(by_key[(b, a)].transforms[i]) for i in good[(b, a)]]
        return []

    out = {}
    for key, pair in by_key.items():
        if decision[key] is not None or not good[key]:
            continue
        a, b = key
        closing = set()
        for k in names:
            if k in key:
                continue
            for ak in user_from(a, k):
                for kb in user_from(k, b):
                    q = compose(ak, kb)
                    closing.update(i for i in good[key]
                                   if apart(q, pair.transforms[i], pair.positions) <= tol)
        closing = sorted(closing)
        if closing and not any(pair.far[i][j] for i in closing for j in closing):
            out[key] = max(closing, key=lambda i: (pair.a[i], -i))
    _CONFIRMED[memo] = out
    return out


def fleet(pairs, tol=2.0, paths=1, min_common=3, v=1.0, veto=False, rounds=1, rescue=True,
          confirm=None):
    """The decision (candidate index or None) of every pair of one row."""
    by_key = {(p.user, p.prior): p for p in pairs}
    decision = {key: ss.scored(p, **ss.MERGER[2]) for key, p in by_key.items()}
    if confirm is not None:
        decision.update(confirmed(pairs, decision, tol, confirm, min_common, v))
    for _ in range(rounds):
        distances = compositions(pairs, decision)
        new = dict(decision)
        for key, pair in by_key.items():
            rows = distances[key]
            if not rows:
                continue
            n = len(pair.candidates)
            near = [[d <= tol for d in row] for row in rows]
            support = [sum(row[i] for row in near) for i in range(n)]
            explained = sum(any(row) for row in near)  # placed where some candidate is
            d = decision[key]
            if d is None:
                if not rescue:
                    continue
                fitting = [i for i in range(n) if support[i] >= paths and
                           pair.passes(i, None, True, v, min_common)]
                if not fitting:
                    continue
                best = max(fitting, key=lambda i: (pair.a[i], -i))
                # No composition may place the prior elsewhere.
                if support[best] == len(rows):
                    new[key] = best
            elif veto and support[d] == 0 and explained >= paths:
                new[key] = None
        decision = new
    return decision


def per_row(data, params):
    """{(label, configuration): counts} of the fleet rule with params (the
    base rule alone with None)."""
    out = {}
    for label, rows in data.items():
        for conf, pairs in rows.items():
            if params is None:
                decision = {(p.user, p.prior): ss.scored(p, **ss.MERGER[2]) for p in pairs}
            else:
                decision = fleet(pairs, **params)
            out[(label, conf)] = ss.count(pairs, lambda p: decision[(p.user, p.prior)])
    return out


def summed(per):
    return [sum(v[k] for v in per.values()) for k in range(4)]


def describe(params):
    return ", ".join(f"{k} {v}" for k, v in params.items())


def thesis_percents(argv):
    """{configuration: percent} of the thesis' check-stage rows at 1 m, read
    from the table_4_1.csv of the first directory of THESIS_SCENE given."""
    for _, label, directory in ss.set_arguments(argv, "fleet_study.py"):
        if label.rsplit(" seed ", 1)[0] == THESIS_SCENE:
            rows = eval_tables.thesis_rows(directory, "fleet_study.py")
            return {conf: 100.0 * s / t for conf, (s, t) in rows.items()}
    return {}


def main(argv):
    sets = ss.load_sets(argv, "fleet_study.py")
    thesis_of = thesis_percents(argv)
    train = sets["train"]
    pct = lambda ok, n: f"{100.0 * ok / n:.2f} %" if n else "–"
    base = summed(per_row(train, None))
    results = []
    for p in ss.grid(tol=[1.5, 3.0], paths=[1, 2, 3], min_common=[0, 3, 6], v=[0.2, 1.0],
                     veto=[False, True], rounds=[1, 2], confirm=[None, 3, 5]):
        results.append((p, summed(per_row(train, p))))
    print("# Fleet consistency of transforms, replayed on recorded candidates\n")
    print("Made by `scripts/run-selection-study.sh` (`fleetmap eval --candidates` on every "
          "scene and seed, then `scripts/fleet_study.py`; the rules are in the script's "
          "docstring). Base: the merger's rule, "
          f"{ss.MERGER[0]}, replayed. Counted: the four check-stage rows at 1 m; successes by "
          "the criterion of 4.2, wrong merges, placed wrong (turned more than "
          f"{ss.PLACED_WRONG_DEG:g} degrees).\n")
    print(f"## The grid, on {', '.join(train)} ({base[1]} pairs)\n")
    print(f"{len(results)} rules. Base rule alone: {base[0]} ({pct(base[0], base[1])}), "
          f"{base[2]} wrong merges, {base[3]} placed wrong.\n")
    print("| Wrong merges at most | Best rule | Successes | Wrong merges | Placed wrong |")
    print("|---:|---|---:|---:|---:|")
    chosen = None
    for budget in [0, base[2], 2 * base[2], 10 ** 6]:
        best = ss.best_within(results, budget, lambda r: r[1])
        shown = "any" if budget == 10 ** 6 else budget
        if best is None:
            print(f"| {shown} | none | | | |")
            continue
        if budget == base[2]:
            chosen = best[0]
        print(f"| {shown} | {describe(best[0])} | {best[1][0]} ({pct(best[1][0], best[1][1])}) "
              f"| {best[1][2]} | {best[1][3]} |")
    list_evidence(sets)
    if chosen is None:
        return
    print(f"\nThe rule with the most successes and no more wrong merges than the base rule's "
          f"on the train set: {describe(chosen)}.")
    variants = [
        ("rescue through 2 compositions (the rule above)", chosen),
        ("rescue through 1 composition", dict(chosen, paths=1)),
        ("veto alone: refuse a merge 1 composition places elsewhere",
         dict(chosen, paths=1, veto=True, rescue=False, rounds=1)),
        ("triangles of weak candidates (score >= 3) first, then the rule above",
         dict(chosen, confirm=3)),
        ("triangles of weak candidates (score >= 5) first, then the rule above",
         dict(chosen, confirm=5)),
    ]
    for which, data in sets.items():
        if not data:
            continue
        print(f"\n## Named variants, {which} set\n")
        print("| Rule | Successes | Wrong merges | Placed wrong |")
        print("|---|---:|---:|---:|")
        b = summed(per_row(data, None))
        print(f"| base: the merger's rule alone | {b[0]} of {b[1]} ({pct(b[0], b[1])}) | {b[2]} | "
              f"{b[3]} |")
        for name, params in variants:
            t = summed(per_row(data, params))
            print(f"| {name} | {t[0]} of {t[1]} ({pct(t[0], t[1])}) | {t[2]} | {t[3]} |")
    for which, data in sets.items():
        if not data:
            continue
        print(f"\n## That rule against the base rule alone, {which} set: {', '.join(data)}\n")
        print("Per scene and configuration, over the set's seeds: success rate (wrong merges, "
              "placed wrong); the thesis' row for the room's walks.\n")
        print("| Scene | Configuration | Merges of the base rule (the fleet's edges) | "
              "Base (the merger's rule) | With the fleet | Thesis |")
        print("|---|---|---:|---:|---:|---:|")
        mine = per_row(data, None)
        theirs = per_row(data, chosen)
        edges = {}
        for label, rows in data.items():
            for conf, pairs in rows.items():
                scene = label.rsplit(" seed ", 1)[0]
                edges[(scene, conf)] = edges.get((scene, conf), 0) + sum(
                    ss.scored(p, **ss.MERGER[2]) is not None for p in pairs)
        for (scene, conf), (a, b) in ss.by_scene(mine, theirs).items():
            thesis = thesis_of.get(conf) if scene == THESIS_SCENE else None
            print(f"| {scene} | {conf} | {edges[(scene, conf)]} of {a[1]} | "
                  f"{pct(a[0], a[1])} ({a[2]}, {a[3]}) | "
                  f"{pct(b[0], b[1])} ({b[2]}, {b[3]}) | "
                  f"{'' if thesis is None else f'{thesis:.2f} %'} |")
        a, b = summed(mine), summed(theirs)
        print(f"| **all** | | {sum(edges.values())} of {a[1]} | "
              f"**{pct(a[0], a[1])} ({a[2]}, {a[3]})** | "
              f"**{pct(b[0], b[1])} ({b[2]}, {b[3]})** | |")


def list_evidence(sets):
    """What the plain method's lists hold, per scene and configuration over
    every seed given: the pairs, those where the plain method is right, those
    where some listed candidate is, and the listed candidates that pass the
    weak check (clear associations, 3 compared hexagons) with at least 4 and
    at least 6 agreeing informative hexagons (N_informative - N_marked), and
    how many of those are right."""
    out = {}
    for data in sets.values():
        for label, rows in data.items():
            scene = label.rsplit(" seed ", 1)[0]
            for conf, pairs in rows.items():
                o = out.setdefault((scene, conf), [0] * 7)
                for p in pairs:
                    o[0] += 1
                    o[1] += p.plain_right
                    o[2] += any(c["right"] for c in p.candidates)
                    for i, c in enumerate(p.candidates):
                        if not p.passes(i, None, True, 1.0):
                            continue
                        agreeing = c["informative"] - c["marked"]
                        o[3] += agreeing >= 4
                        o[4] += agreeing >= 4 and c["right"]
                        o[5] += agreeing >= 6
                        o[6] += agreeing >= 6 and c["right"]
    print("\n## What the lists hold, every seed given\n")
    print("Per scene and configuration: the pairs; those where the plain method is right; "
          "those whose list (the first 30) holds a right candidate; listed candidates with "
          "clear associations, 3 or more compared hexagons and 4 or more (6 or more) agreeing "
          "informative hexagons, of them right.\n")
    print("| Scene | Configuration | Pairs | Plain right | A right candidate listed | "
          ">= 4 agreeing (right) | >= 6 agreeing (right) |")
    print("|---|---|---:|---:|---:|---:|---:|")
    for (scene, conf), o in out.items():
        print(f"| {scene} | {conf} | {o[0]} | {o[1]} | {o[2]} | {o[3]} ({o[4]}) | "
              f"{o[5]} ({o[6]}) |")


if __name__ == "__main__":
    main(sys.argv[1:])
