#!/usr/bin/env python3
"""Selection rules of the check stage simulated on recorded candidates.

Reads the candidates.jsonl files that `fleetmap eval --candidates` writes
(every check-stage row's pairs, each with the plain method's first N_list
candidates and their evidence), replays the rule the dumps were made with
(the informative options with association_margin 1.5 and
duplicate_distance_m 3) and checks that it picks exactly the candidate the
real check stage accepted, then
replays two families of rules over a grid of their parameters and reports
(overall, and the best rule of each scene), and the merger's rule loosened
where the plain method lists no rival (loosened) or where the prior map's
transmitters do not repeat under a rigid move (constellation),
the successes (the criterion of thesis 4.2: a merge succeeds if its candidate
is right, a rejection if the plain method was wrong), the wrong merges and
those placed wrong (turned more than 10 degrees) of each, at 1 m, over every
scene and seed given:

  first passing (the merger's family): the first candidate that no candidate
      elsewhere out-associates by `delta` or more, whose associations are
      clear, that compares at least 3 hexagons and `min_inf` informative
      ones, and marks at most `v` of them (eq. 3.16);
  scored: the candidate of highest score N_informative - w * N_marked (of
      the whole list with `of_all`, as CANDIDATE_SELECTION_SEPARATED; else
      of those that pass, as with separation_among_passing), accepted if it
      passes the same rules with `min_inf` replaced by a least score `smin`
      and leads every candidate elsewhere that associates at least (its
      associations - gamma) by `margin` (the separated selection of
      docs/method.md generalized).

"Elsewhere": more than 2 m apart on some prior transmitter, as the
outsupported rule and the separated selection measure it. Only the Python
standard library is used. Made by scripts/run-selection-study.sh; writes
Markdown to stdout (docs/evaluation/selection_study.md).

  selection_study.py train:LABEL=DIR ... [check:LABEL=DIR ...]

The grid runs on the train set; the merger's matching
(config/matching-regularized.txtpb) is compared with the one before it
(config/matching-separated-clear.txtpb) on both, each replayed as the
scored rule its file gives (rule_of_config reads the file; a field the
recorded candidates cannot replay ends the script naming it).
"""

import functools
import itertools
import json
import math
import os
import sys

CONFIGURATIONS = [
    "Rotation + Check stage",
    "Standard, NT = 2 + Check stage",
    "Standard, NT = 3 + Check stage",
    "Standard, NT = 4 + Check stage",
]
APART_M = 2.0        # "elsewhere" (outsupported_distance_m, separation_distance_m)
MIN_COMMON = 3       # min_common_cells of config/matching-informative.txtpb
PLACED_WRONG_DEG = 10.0


class Pair:
    """One pair of one check-stage row: its candidates and what the merger did."""

    def __init__(self, d):
        self.user, self.prior = d["user"], d["prior"]
        self.candidates = d["candidates"]
        # The candidates' transforms (angle, x, y) and the prior's points,
        # for rules across a fleet (scripts/fleet_study.py).
        self.transforms = [tuple(c["user_from_prior"]) for c in self.candidates]
        self.positions = [tuple(q) for q in d["prior_positions"]]
        self.plain_right = d["plain_right"]
        self.accepted = d["accepted"]
        n = len(self.candidates)
        self.far = [[d["apart_m"][i * n + j] > APART_M for j in range(n)] for i in range(n)]
        self.a = [c["associations"] for c in self.candidates]
        # outsupported[delta][i]: a candidate elsewhere associates delta more.
        self.outsupported = {
            delta: [any(self.a[j] >= self.a[i] + delta and self.far[i][j] for j in range(n))
                    for i in range(n)]
            for delta in (1, 2)
        }

    def passes(self, i, delta, clear, v, min_common=MIN_COMMON, min_obs=0):
        """min_obs: min_observed_common_cells, the compared hexagons both
        maps observed (`observed`, recorded since 2026-12-25)."""
        c = self.candidates[i]
        if delta is not None and self.outsupported[delta][i]:
            return False
        if clear and c["unclear"]:
            return False
        if min_obs and c["observed"] < min_obs:
            return False
        return c["compared"] >= min_common and c["marked"] <= v * c["compared"] + 1e-12


def first_passing(pair, min_inf=6, v=0.1, delta=1, clear=True):
    for i, c in enumerate(pair.candidates):
        if pair.passes(i, delta, clear, v) and c["informative"] >= min_inf:
            return i
    return None


def scored(pair, w=3.0, smin=3, margin=5, delta=1, gamma=0, v=1.0, clear=True, of_all=True,
           min_common=MIN_COMMON, min_obs=0):
    """of_all: the highest score of the whole list must pass the rules, as
    CANDIDATE_SELECTION_SEPARATED has it (ChooseSeparated); otherwise the
    highest of those that pass."""
    score = [c["informative"] - w * c["marked"] for c in pair.candidates]
    best = None
    for i in range(len(pair.candidates)):
        if not of_all and (score[i] < smin or
                           not pair.passes(i, delta, clear, v, min_common, min_obs)):
            continue
        # Ties: of the whole list the earlier (ChooseSeparated); of the
        # passing ones the one that associates more, then the earlier.
        rank = (score[i],) if of_all else (score[i], pair.a[i])
        if best is None or rank > ((score[best],) if of_all else (score[best], pair.a[best])):
            best = i
    if (best is None or score[best] < smin or
            not pair.passes(best, delta, clear, v, min_common, min_obs)):
        return None
    for j in range(len(pair.candidates)):
        if (pair.far[best][j] and pair.a[j] >= pair.a[best] - gamma and
                score[j] > score[best] - margin):
            return None
    return best


def loosened(pair, loose, gamma_r=0):
    """The merger's rule made looser where the geometry is unambiguous: the
    candidate the scored rule with the `loose` parameters picks is taken if
    the plain method lists no candidate elsewhere that associates at least
    (its associations - gamma_r); otherwise the merger's rule decides."""
    i = scored(pair, **loose)
    if i is not None and not any(pair.far[i][j] and pair.a[j] >= pair.a[i] - gamma_r
                                 for j in range(len(pair.candidates))):
        return i
    return scored(pair, **MERGER[2])


@functools.lru_cache(maxsize=None)
def repeats(points, share, tol_m=1.0):
    """Whether the constellation repeats: a rigid move that displaces some
    point more than APART_M (defined by two points onto two others of about
    the same distance) puts at least max(3, ceil(share * n)) of the n points
    within tol_m of one of them, as the room's quarter turn does. points is
    a tuple of (x, y)."""
    n = len(points)
    need = max(3, math.ceil(share * n))
    for i, j, k, l in itertools.product(range(n), repeat=4):
        if i == j or k == l or (i, j) == (k, l):
            continue
        if abs(math.dist(points[k], points[l]) - math.dist(points[i], points[j])) > tol_m:
            continue
        a = (math.atan2(points[l][1] - points[k][1], points[l][0] - points[k][0]) -
             math.atan2(points[j][1] - points[i][1], points[j][0] - points[i][0]))
        c, s = math.cos(a), math.sin(a)
        tx = points[k][0] - (c * points[i][0] - s * points[i][1])
        ty = points[k][1] - (s * points[i][0] + c * points[i][1])
        moved = [(c * x - s * y + tx, s * x + c * y + ty) for x, y in points]
        if max(math.dist(m, q) for m, q in zip(moved, points)) <= APART_M:
            continue
        if sum(min(math.dist(m, q) for q in points) < tol_m for m in moved) >= need:
            return True
    return False


def constellation(pair, loose, share):
    """The merger's rule where the prior map's transmitters repeat (repeats),
    the scored rule with the `loose` parameters where they do not."""
    return scored(pair, **(MERGER[2] if repeats(tuple(pair.positions), share) else loose))


def load(directory):
    """The pairs of every check-stage row at 1 m, by configuration."""
    rows = {c: [] for c in CONFIGURATIONS}
    seen = set()
    with open(os.path.join(directory, "candidates.jsonl")) as f:
        for line in f:
            d = json.loads(line)
            key = (d["configuration"], d["user"], d["prior"])
            if d["hex_side_m"] != 1.0 or d["configuration"] not in rows or key in seen:
                continue  # Tables 4.1 and 4.2 share the standard rows at 1 m
            seen.add(key)
            rows[d["configuration"]].append(Pair(d))
    return rows


def judge(pairs, rule, **params):
    """(successes, pairs, wrong merges, placed wrong) of a rule over pairs."""
    return count(pairs, lambda pair: rule(pair, **params))


def count(pairs, pick):
    """(successes, pairs, wrong merges, placed wrong) of the candidates picked
    (an index, or None for a refusal), by the criterion of 4.2 as recorded: a
    merge succeeds if its candidate is right, a refusal if the plain method
    was wrong."""
    ok = wrong = placed_wrong = 0
    for pair in pairs:
        i = pick(pair)
        if i is None:
            ok += not pair.plain_right
            continue
        c = pair.candidates[i]
        ok += c["right"]
        wrong += not c["right"]
        placed_wrong += (not c["right"]) and c["rotation_error_deg"] > PLACED_WRONG_DEG
    return ok, len(pairs), wrong, placed_wrong


def total(data, rule, **params):
    per = {}
    for label, rows in data.items():
        for conf, pairs in rows.items():
            per[(label, conf)] = judge(pairs, rule, **params)
    s = [sum(v[k] for v in per.values()) for k in range(4)]
    return s, per


def grid(**axes):
    keys = list(axes)
    for values in itertools.product(*axes.values()):
        yield dict(zip(keys, values))


def describe(name, params):
    shown = {k: ("off" if v is None else v) for k, v in params.items()}
    return name + (" " if shown else "") + ", ".join(f"{k} {v}" for k, v in shown.items())


# The rules the report names. The dumps are made with
# config/matching-informative.txtpb plus association_margin 1.5 and
# duplicate_distance_m 3, so that every candidate's `unclear` is recorded;
# the informative options themselves are first passing without it.
INFORMATIVE = ("config/matching-informative.txtpb (the merger's until 2026-12-18)", first_passing,
               {"clear": False})
STUDY = ("config/matching-informative.txtpb, association_margin 1.5, duplicate_distance_m 3",
         first_passing, {})
HERE = os.path.dirname(os.path.abspath(__file__))
# What the recorded candidates fix (the dumps' options, as
# config/matching-informative.txtpb has them): a replayed config must have
# the same, or the replay is not its rule.
RECORDED = {"association_distance_m": "2.0", "accept_first_without_overlap": "false",
            "min_common_cells": str(MIN_COMMON), "informative_by_base_rate": "true",
            "separation_distance_m": str(APART_M)}
UNCLEAR = {"association_margin": "1.5", "duplicate_distance_m": "3.0"}  # as recorded


def number(text):
    """4.0 -> 4 (as the grid writes its least scores and margins), 2.5 -> 2.5."""
    value = float(text)
    return int(value) if value.is_integer() else value


def rule_of_config(path, recorded=None):
    """The scored rule's parameters that a shipped matching config with the
    separated selection among the passing candidates stands for, read from
    the config itself (so that the page replays the file, not a copy of it).
    recorded: the fields the recorded candidates fix (RECORDED unless
    given; scripts/ray_selection_study.py gives those of its rays). Exits
    naming the file, the field and its value where the config is not a
    rule the recorded candidates can replay."""
    recorded = RECORDED if recorded is None else recorded
    fields = {}
    with open(path) as f:
        for n, line in enumerate(f, 1):
            line = line.split("#", 1)[0].strip()
            if not line:
                continue
            key, sep, value = (part.strip() for part in line.partition(":"))
            if not sep or not value:
                sys.exit(f"{path}:{n}: expected 'field: value', not '{line}'")
            fields[key] = value
    shown = os.path.relpath(path, os.path.join(HERE, ".."))
    if shown.startswith(".."):
        shown = path

    def refuse(key, why):
        sys.exit(f"selection_study.py: {shown}: {key}: {fields.get(key, '(unset)')} {why}")

    def take(key, cast=number):
        if key not in fields:
            refuse(key, "is needed to replay the rule")
        try:
            value = cast(fields[key])
        except ValueError:
            sys.exit(f"selection_study.py: {shown}: {key}: '{fields[key]}' is not a number")
        del fields[key]
        return value

    if fields.get("selection") != "CANDIDATE_SELECTION_SEPARATED":
        refuse("selection", "is not the separated selection")
    del fields["selection"]
    def same(key, want):
        try:
            return number(fields[key]) == number(want)
        except ValueError:  # true, false
            return fields[key] == want

    for key, want in recorded.items():
        if key not in fields or not same(key, want):
            refuse(key, f"differs from the recorded candidates' {want}")
        del fields[key]
    clear = all(key in fields for key in UNCLEAR)  # unclear associations refused
    for key, want in UNCLEAR.items():
        if key in fields and not same(key, want):
            refuse(key, f"differs from the recorded candidates' {want}")
        fields.pop(key, None)
    delta = None
    if "outsupported_distance_m" in fields:
        if not same("outsupported_distance_m", str(APART_M)):
            refuse("outsupported_distance_m", f"is not the recorded {APART_M}")
        del fields["outsupported_distance_m"]
        delta = 1
    gamma = 0  # rivals elsewhere: those that associate at least as many
    if "separation_association_slack" in fields:
        gamma = take("separation_association_slack", int)
    min_obs = 0
    if "min_observed_common_cells" in fields:
        min_obs = take("min_observed_common_cells", int)
    params = {"w": float(take("separation_marked_weight")), "smin": take("separation_min_score"),
              "margin": take("separation_margin"), "delta": delta, "gamma": gamma,
              "v": float(take("v_threshold")), "clear": clear,
              "of_all": take("separation_among_passing", str) != "true"}
    if min_obs:
        params["min_obs"] = min_obs
    if fields:
        key = sorted(fields)[0]
        refuse(key, "is not a field the replay knows")
    return params


def shipped(name, label):
    path = os.path.join(HERE, "..", "config", f"matching-{name}.txtpb")
    return (f"config/matching-{name}.txtpb ({label})", scored, rule_of_config(path))


SEPARATED_CLEAR = shipped("separated-clear", "the merger's until 2026-12-24")
MERGER = shipped("regularized", "the merger's since 2026-12-24")


def best_within(results, budget, counts):
    """Of results, the one with the most successes among those with at most
    budget wrong merges (ties: fewer wrong merges, then fewer placed wrong,
    then the earlier); None if none fits. counts(result) gives its
    (successes, pairs, wrong merges, placed wrong)."""
    fitting = [r for r in results if counts(r)[2] <= budget]
    if not fitting:
        return None
    return max(fitting, key=lambda r: (counts(r)[0], -counts(r)[2], -counts(r)[3]))


def check_cell(check, rule, params):
    """The budget table's last cell: the rule replayed on the check set,
    "successes (percent) (wrong merges, placed wrong)"; nothing without a
    check set."""
    if not check:
        return ""
    t = total(check, rule, **params)[0]
    return f" {t[0]} ({100.0 * t[0] / t[1]:.2f} %) ({t[2]}, {t[3]}) |"


def set_arguments(argv, program):
    """(set, label, directory) of each argument train:LABEL=DIR or
    check:LABEL=DIR."""
    out = []
    for arg in argv:
        which, _, rest = arg.partition(":")
        label, _, directory = rest.partition("=")
        if which not in ("train", "check") or not directory:
            sys.exit(f"{program}: argument {arg!r}: expected train:LABEL=DIR or check:LABEL=DIR")
        out.append((which, label, directory))
    return out


def load_sets(argv, program):
    """{"train": {label: rows}, "check": {label: rows}} of the arguments
    train:LABEL=DIR and check:LABEL=DIR."""
    sets = {"train": {}, "check": {}}
    for which, label, directory in set_arguments(argv, program):
        sets[which][label] = load(directory)
    return sets


def by_scene(mine, theirs):
    """{(scene, configuration): [counts of mine, counts of theirs]}, summed
    over the seeds (labels "SCENE seed N")."""
    out = {}
    for key in mine:
        scene = key[0].rsplit(" seed ", 1)[0]
        sums = out.setdefault((scene, key[1]), [[0] * 4, [0] * 4])
        for k in range(4):
            sums[0][k] += mine[key][k]
            sums[1][k] += theirs[key][k]
    return out


def scene_counts(per):
    """{scene: [successes, pairs, wrong merges, placed wrong]} of a rule's
    counts per (label, configuration), labels "SCENE seed N", summed over
    the seeds and configurations."""
    out = {}
    for (label, _), c in per.items():
        sums = out.setdefault(label.rsplit(" seed ", 1)[0], [0] * 4)
        for k in range(4):
            sums[k] += c[k]
    return out


def best_per_scene(results, everywhere=False):
    """{scene: (result, its scene_counts)}: per scene, the rule with the most
    successes there among those with no wrong merge there (with everywhere:
    on any scene; ties: the earlier). results are (name, rule, params,
    totals, per), as main builds them."""
    best = {}
    for r in results:
        counts = scene_counts(r[4])
        if everywhere and any(c[2] for c in counts.values()):
            continue
        for scene, c in counts.items():
            if c[2] == 0 and (scene not in best or c[0] > best[scene][1][scene][0]):
                best[scene] = (r, counts)
    return best


def scene_cells(counts, scenes):
    """"rate (wrong merges, placed wrong)" per scene, joined as table cells."""
    return " | ".join(f"{100.0 * counts[sc][0] / counts[sc][1]:.2f} % ({counts[sc][2]}, "
                      f"{counts[sc][3]})" for sc in scenes)


def print_rule_header(scenes):
    """The header of a table of print_rule_row rows."""
    print("| Rule | " + " | ".join(scenes) + " | Train set | Check set |")
    print("|---|" + "---:|" * (len(scenes) + 2))


def print_rule_row(name, train, check, rule, params, scenes):
    """A table row of a rule replayed: per scene of the train set, then the
    train set's and the check set's totals."""
    t = total(train, rule, **params)
    print(f"| {name} | {scene_cells(scene_counts(t[1]), scenes)} | {t[0][0]} "
          f"({100.0 * t[0][0] / t[0][1]:.2f} %) ({t[0][2]}, {t[0][3]}) |"
          + (check_cell(check, rule, params) or " |"))


def main(argv):
    sets = load_sets(argv, "selection_study.py")
    # The study's rule replayed must pick what the check stage picked.
    for data in sets.values():
        for label, rows in data.items():
            for conf, pairs in rows.items():
                for pair in pairs:
                    pick = first_passing(pair)
                    if pick != pair.accepted:
                        sys.exit(f"selection_study.py: {label}, {conf}: the rule replayed "
                                 f"picks {pick}, the check stage took {pair.accepted}")
    train = sets["train"]
    results = []
    for p in grid(min_inf=[2, 3, 4, 5, 6, 8], v=[0.05, 0.1, 0.15, 0.2, 1.0], delta=[1, 2, None],
                  clear=[True, False]):
        results.append((describe("first passing:", p), first_passing, p) +
                       total(train, first_passing, **p))
    for p in grid(w=[1, 2, 3], smin=[1, 2, 3, 4, 6], margin=[1, 2, 3, 5], delta=[1, None],
                  gamma=[0, 99], v=[0.1, 0.2, 1.0], clear=[True], of_all=[True, False]):
        results.append((describe("scored:", p), scored, p) + total(train, scored, **p))
    base = total(train, STUDY[1], **STUDY[2])
    n_pairs = base[0][1]
    pct = lambda ok, n=n_pairs: f"{100.0 * ok / n:.2f} %"
    print("# Selection rules replayed on recorded candidates\n")
    print("Made by `scripts/run-selection-study.sh`: `fleetmap eval --candidates` with "
          f"{STUDY[0]} on every scene and seed, then `scripts/selection_study.py`, which "
          "replays that rule and checks that it picks, on every pair, the candidate the check "
          "stage itself accepted. Counted: the four check-stage rows at 1 m (rotation, NT = 2, "
          "3, 4); successes by the criterion of 4.2, wrong merges, and those placed wrong "
          f"(turned more than {PLACED_WRONG_DEG:g} degrees).\n")
    check = sets["check"]
    print(f"## The grid, on {', '.join(train)} ({n_pairs} pairs)\n")
    print(f"{len(results)} rules of two families (the script's docstring)."
          + (" Each rule chosen there is also replayed on the check set, "
             f"{', '.join(check)}, which it was not chosen on." if check else "") + "\n")
    print("| Wrong merges at most | Best rule | Successes | Wrong merges | Placed wrong |"
          + (" Check set: successes (wrong merges, placed wrong) |" if check else ""))
    print("|---:|---|---:|---:|---:|" + ("---:|" if check else ""))
    for name, rule, params in (INFORMATIVE, STUDY, SEPARATED_CLEAR, MERGER):
        t = total(train, rule, **params)[0]
        print(f"| ({name}) | {describe('first passing:' if rule is first_passing else 'scored:', params)} "
              f"| {t[0]} ({pct(t[0])}) | {t[2]} | {t[3]} |" + check_cell(check, rule, params))
    for budget in [0, 5, 10, base[0][2], 20, 40, 80, 10 ** 6]:
        best = best_within(results, budget, lambda r: r[3])
        shown = "any" if budget == 10 ** 6 else budget
        if best is None:
            print(f"| {shown} | none | | | |" + (" |" if check else ""))
            continue
        print(f"| {shown} | {best[0]} | {best[3][0]} ({pct(best[3][0])}) | {best[3][2]} | "
              f"{best[3][3]} |" + check_cell(check, best[1], best[2]))
    dominating = [r for r in results
                  if r[3][0] >= base[0][0] and r[3][2] <= base[0][2] and r[3][3] <= base[0][3]
                  and r[3][:4] != base[0][:4]]
    print(f"\nRules at least as good as the study's own on all three counts and better on "
          f"one: {len(dominating)}; the ten with the most successes:\n")
    for r in sorted(dominating, key=lambda r: (-r[3][0], r[3][2], r[3][3]))[:10]:
        print(f"- {r[0]}: {r[3][0]} successes, {r[3][2]} wrong merges, {r[3][3]} placed wrong")
    scenes = list(scene_counts(base[1]))
    print("\n## The best rule of each scene\n")
    print("Per scene, over the seeds of the train set: of the grid's rules, the one with the most "
          "successes on that scene among those with no wrong merge there, and what it does on "
          "every scene over the same seeds: success rate (wrong merges, placed wrong). A rule "
          "best for one scene that merges wrongly on another is one no merger can use for "
          "both: it does not know which scene its maps come from. The rows \"no wrong merge on any "
          "scene\" choose among the rules that merge no pair of the train set wrongly.\n")
    print("| Best for | Rule | " + " | ".join(scenes) + " |")
    print("|---|---|" + "---:|" * len(scenes))
    merger_counts = scene_counts(total(train, MERGER[1], **MERGER[2])[1])
    shown_rows = [(f"({MERGER[0]})", describe("scored:", MERGER[2]), merger_counts)]
    for everywhere, suffix in ((False, ""), (True, ", no wrong merge on any scene")):
        best = best_per_scene(results, everywhere)
        for scene in scenes:
            if scene in best:
                shown_rows.append((scene + suffix, best[scene][0][0], best[scene][1]))
    for name, rule_name, counts in shown_rows:
        print(f"| {name} | {rule_name} | {scene_cells(counts, scenes)} |")
    print("\n## The merger's rule loosened where no rival is listed\n")
    print("The scored rule with a smaller weight w and least score smin (the rest as the "
          "merger's) takes its candidate when the plain method lists no candidate elsewhere "
          "that associates at least as many transmitters, less gamma; otherwise the merger's "
          "rule decides. Per scene, over the seeds of the train set, success rate (wrong "
          "merges, placed wrong); then the train set's and the check set's totals.\n")
    print_rule_header(scenes)
    for p in grid(w=[1.0, 2.0], smin=[1, 2, 3, 4], gamma=[0, 1]):
        params = {"loose": dict(MERGER[2], w=p["w"], smin=p["smin"]), "gamma_r": p["gamma"]}
        print_rule_row(f"loosened: w {p['w']:g}, smin {p['smin']}, gamma {p['gamma']}", train,
                       check, loosened, params, scenes)
    print("\n## The merger's rule loosened where the prior map does not repeat\n")
    print("The scored rule with a smaller weight w and least score smin (the rest as the "
          "merger's) decides where the prior map's transmitters do not repeat under a rigid "
          f"move of more than {APART_M:g} m (`repeats`: at least the share of them, and 3, "
          "within 1 m of one of them after the move); the merger's rule decides where they "
          "do. First the share of the train set's pairs whose prior map repeats, then per "
          "scene, over the seeds of the train set, success rate (wrong merges, placed "
          "wrong), and the train set's and the check set's totals.\n")
    print_rule_header(scenes)
    for share in (0.6, 0.8):
        flagged = {}
        for label, rows in train.items():
            cell = flagged.setdefault(label.rsplit(" seed ", 1)[0], [0, 0])
            for pairs in rows.values():
                cell[0] += sum(repeats(tuple(p.positions), share) for p in pairs)
                cell[1] += len(pairs)
        print(f"| prior map repeats, share {share:g} | " + " | ".join(
            pct(flagged[sc][0], flagged[sc][1]) for sc in scenes) + " | | |")
        for p in grid(w=[1.0, 2.0], smin=[2, 4]):
            params = {"loose": dict(MERGER[2], w=p["w"], smin=p["smin"]), "share": share}
            print_rule_row(f"constellation: share {share:g}, w {p['w']:g}, smin {p['smin']}",
                           train, check, constellation, params, scenes)
    for which, data in sets.items():
        if not data:
            continue
        print(f"\n## The merger's rule against the one before it, {which} set: "
              f"{', '.join(data)}\n")
        print("Per scene, over the set's seeds: success rate (wrong merges, placed wrong).\n")
        print(f"| Scene | Configuration | {SEPARATED_CLEAR[0]} | {MERGER[0]} |")
        print("|---|---|---:|---:|")
        mine = total(data, SEPARATED_CLEAR[1], **SEPARATED_CLEAR[2])
        theirs = total(data, MERGER[1], **MERGER[2])
        for (scene, conf), (a, b) in by_scene(mine[1], theirs[1]).items():
            print(f"| {scene} | {conf} | {pct(a[0], a[1])} ({a[2]}, {a[3]}) | "
                  f"{pct(b[0], b[1])} ({b[2]}, {b[3]}) |")
        a, b = mine[0], theirs[0]
        print(f"| **all** | | **{pct(a[0], a[1])} ({a[2]}, {a[3]})** | "
              f"**{pct(b[0], b[1])} ({b[2]}, {b[3]})** |")


if __name__ == "__main__":
    main(sys.argv[1:])
