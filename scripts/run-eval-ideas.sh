#!/usr/bin/env bash
# Measures the ideas of issue 3 that are matching options (a minimum overlap
# that grows with the maps, a statistical test on the counters instead of
# eq. 3.14's fixed H_threshold, the outsupported rule, a shift tolerance of
# the mismatch, the informative options' V_threshold, the area-weighted
# move of the prior map, the refusal of unclear associations and the
# informative hexagons judged against a transmitter's base rate) with the
# thesis' protocol (fleetmap eval) on the symmetric room and, for the shift
# tolerance, the separated selection, V_threshold, the area-weighted move
# and unclear associations, the office floor and its long tours, and the room
# walked in long tours, seeds 1-3, against the shipped strict and informative
# options; writes the check-stage rows at 1 m to docs/evaluation/ideas.md
# and .csv. Two runs at a time, ~5-40 s each; about 30 minutes on 2 cores.
# The informative options include outsupported_distance_m 2 since 2026-12-17
# and informative_by_base_rate since 2026-12-18.
#   scripts/run-eval-ideas.sh
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh build >/dev/null
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# label|--config base|scene (room: symmetric_room, office: office_floor)|extra flags
settings=(
  "strict (config/matching-strict.txtpb)|strict|room|"
  "strict, min_common_fraction 0.3|strict|room|--min-common-fraction 0.3"
  "strict, min_common_fraction 0.5|strict|room|--min-common-fraction 0.5"
  "strict, min_common_fraction 0.7|strict|room|--min-common-fraction 0.7"
  "strict, min_common_fraction 0.9|strict|room|--min-common-fraction 0.9"
  "strict, Bayes factor 1.5|strict|room|--mismatch-test bayes-factor --bayes-factor 1.5"
  "strict, Bayes factor 3|strict|room|--mismatch-test bayes-factor --bayes-factor 3"
  "strict, Bayes factor 6|strict|room|--mismatch-test bayes-factor --bayes-factor 6"
  "strict, outsupported_distance_m 2|strict|room|--outsupported-distance 2"
  "informative (config/matching-informative.txtpb, the merger's until 2026-12-18)|informative|room|"
  "informative, v_threshold 0.15|informative|room|--v-threshold 0.15"
  "informative, v_threshold 0.2 (the thesis')|informative|room|--v-threshold 0.2"
  "informative without outsupported_distance_m (until 2026-12-17)|informative|room|--outsupported-distance 0"
  "informative without informative_by_base_rate (until 2026-12-18)|informative|room|--no-informative-by-base-rate"
  "informative, area_weighted_move|informative|room|--area-weighted-move"
  "informative, association_margin 1.5|informative|room|--association-margin 1.5"
  "informative, duplicate_distance_m 3|informative|room|--duplicate-distance 3"
  "informative, association_margin 1.5, duplicate_distance_m 3|informative|room|--association-margin 1.5 --duplicate-distance 3"
  "informative, area_weighted_move, association_margin 1.5, duplicate_distance_m 3|informative|room|--area-weighted-move --association-margin 1.5 --duplicate-distance 3"
  "informative, min_common_fraction 0.5|informative|room|--min-common-fraction 0.5"
  "informative, Bayes factor 1.5|informative|room|--mismatch-test bayes-factor --bayes-factor 1.5"
  "informative, Bayes factor 3|informative|room|--mismatch-test bayes-factor --bayes-factor 3"
  "strict, mismatch_tolerance_rings 1|strict|room|--mismatch-tolerance 1"
  "informative, mismatch_tolerance_rings 1|informative|room|--mismatch-tolerance 1"
  "informative, mismatch_tolerance_rings 1, v_threshold 0|informative|room|--mismatch-tolerance 1 --v-threshold 0"
  "strict (config/matching-strict.txtpb)|strict|office|"
  "strict, mismatch_tolerance_rings 1|strict|office|--mismatch-tolerance 1"
  "informative (config/matching-informative.txtpb, the merger's until 2026-12-18)|informative|office|"
  "informative without informative_by_base_rate (until 2026-12-18)|informative|office|--no-informative-by-base-rate"
  "informative, v_threshold 0.15|informative|office|--v-threshold 0.15"
  "informative, v_threshold 0.2 (the thesis')|informative|office|--v-threshold 0.2"
  "informative, mismatch_tolerance_rings 1|informative|office|--mismatch-tolerance 1"
  "informative, mismatch_tolerance_rings 1, v_threshold 0|informative|office|--mismatch-tolerance 1 --v-threshold 0"
  "informative, area_weighted_move|informative|office|--area-weighted-move"
  "informative, association_margin 1.5|informative|office|--association-margin 1.5"
  "informative, duplicate_distance_m 3|informative|office|--duplicate-distance 3"
  "informative, association_margin 1.5, duplicate_distance_m 3|informative|office|--association-margin 1.5 --duplicate-distance 3"
  "informative, area_weighted_move, association_margin 1.5, duplicate_distance_m 3|informative|office|--area-weighted-move --association-margin 1.5 --duplicate-distance 3"
  "separated (config/matching-separated.txtpb)|separated|room|"
  "separated (config/matching-separated.txtpb)|separated|office|"
  "strict (config/matching-strict.txtpb)|strict|tours|"
  "informative (config/matching-informative.txtpb, the merger's until 2026-12-18)|informative|tours|"
  "informative without informative_by_base_rate (until 2026-12-18)|informative|tours|--no-informative-by-base-rate"
  "informative, v_threshold 0.15|informative|tours|--v-threshold 0.15"
  "informative, v_threshold 0.2 (the thesis')|informative|tours|--v-threshold 0.2"
  "informative, area_weighted_move|informative|tours|--area-weighted-move"
  "informative, association_margin 1.5|informative|tours|--association-margin 1.5"
  "informative, duplicate_distance_m 3|informative|tours|--duplicate-distance 3"
  "informative, association_margin 1.5, duplicate_distance_m 3|informative|tours|--association-margin 1.5 --duplicate-distance 3"
  "informative, area_weighted_move, association_margin 1.5, duplicate_distance_m 3|informative|tours|--area-weighted-move --association-margin 1.5 --duplicate-distance 3"
  "separated (config/matching-separated.txtpb)|separated|tours|"
  "strict (config/matching-strict.txtpb)|strict|roomtours|"
  "informative (config/matching-informative.txtpb, the merger's until 2026-12-18)|informative|roomtours|"
  "informative without informative_by_base_rate (until 2026-12-18)|informative|roomtours|--no-informative-by-base-rate"
  "separated (config/matching-separated.txtpb)|separated|roomtours|"
)
jobs=()
for i in "${!settings[@]}"; do
  IFS='|' read -r _ base scene flags <<< "${settings[$i]}"
  for seed in 1 2 3; do
    jobs+=("$i $seed $base $scene $flags")
  done
done
total=${#jobs[@]}
printf '%s\n' "${jobs[@]}" | xargs -P2 -d '\n' -n1 sh -c '
  set -- $1
  i=$1; seed=$2; base=$3; scene=$4; shift 4
  case $scene in
    room) scenario=config/scenarios/symmetric_room.txtpb ;;
    office) scenario=config/scenarios/office_floor.txtpb ;;
    tours) scenario=config/scenarios/office_tours.txtpb ;;
    roomtours) scenario=config/scenarios/room_tours.txtpb ;;
    *) echo "unknown scene $scene" >&2; exit 255 ;;
  esac
  out="$0/s$i-seed$seed"
  build/tools/fleetmap eval --scenario "$scenario" --seed "$seed" \
    --config "config/matching-$base.txtpb" "$@" \
    -o "$out" > "$out.log" 2>&1 || { echo "run $i seed $seed failed: $out.log" >&2; cat "$out.log" >&2; exit 255; }
  echo "ideas: setting $i, seed $seed done" >&2
' "$tmp"
labels="$tmp/labels.txt"
for s in "${settings[@]}"; do
  IFS='|' read -r label _ scene _ <<< "$s"
  echo "$scene|$label"
done > "$labels"
python3 - "$tmp" "$labels" "$(date -u +%F)" <<'PY'
import csv, sys
sys.path.insert(0, "scripts")
import eval_tables
tmp, labels, day = sys.argv[1], open(sys.argv[2]).read().splitlines(), sys.argv[3]
rows = {"Standard, NT = 3 + Check stage": "NT = 3", "Standard, NT = 4 + Check stage": "NT = 4"}
scenes = {"room": "The symmetric room (config/scenarios/symmetric_room.txtpb), 105 pairs",
          "office": "The office floor (config/scenarios/office_floor.txtpb), 78 pairs "
                    "(fewer at NT = 3 and 4, where the plain method cannot match every pair: 77 and 63 on seed 1)",
          "tours": "The office floor walked in six long tours (config/scenarios/office_tours.txtpb), 21 pairs",
          "roomtours": "The symmetric room walked in 14 long tours (config/scenarios/room_tours.txtpb), 105 pairs"}
md = [
    "# Ideas of issue 3 measured: growing minimum overlap, statistical test, outsupported rule, shift tolerance, separated selection, area-weighted move, unclear associations, informative against the base rate",
    "",
    f"Regenerate with `scripts/run-eval-ideas.sh` ({day}; `fleetmap eval`, seeds 1-3, the",
    "check-stage rows at 1 m). Each cell: success rate (4.2) and, in brackets, wrong merges",
    "accepted. \"All rows\" adds the wrong merges of every check-stage row at 1 m (rotation,",
    "NT = 2, 3, 4) of the three seeds, and \"placed wrong\" those of them turned more than 10°",
    "or with a transmitter displaced more than 2 m (the rest are placed right and fail 4.2 on",
    "an association: a confused or duplicated transmitter; `wrong_merges.md` of each run).",
    "Thesis (its room): NT = 3 78.43 %, NT = 4 84.04 %.",
    "See [../evaluation.md](../evaluation.md).",
]
out = [["scene", "setting", "seed", "method", "success_rate", "wrong_merges"]]
entries = [line.split("|", 1) for line in labels]
for scene, title in scenes.items():
    md += ["", f"## {title}", "",
           "| Setting | NT = 3, seed 1 | seed 2 | seed 3 | NT = 4, seed 1 | seed 2 | seed 3 | All rows: wrong merges | placed wrong |",
           "|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for i, (where, label) in enumerate(entries):
        if where != scene:
            continue
        cells = {}
        wrong_all = 0
        placed_wrong = 0
        for seed in (1, 2, 3):
            placed_wrong += eval_tables.placed_wrong(f"{tmp}/s{i}-seed{seed}",
                                                     "run-eval-ideas.sh")
            with open(f"{tmp}/s{i}-seed{seed}/table_4_1.csv") as f:
                for r in csv.DictReader(f):
                    if r["check_stage"] != "true":
                        continue
                    wrong_all += int(r["wrong_merges"])
                    out.append([scene, label, seed, r["method"], r["success_rate"],
                                r["wrong_merges"]])
                    if r["method"] in rows:
                        cells[(rows[r["method"]], seed)] = (
                            f"{100 * float(r['success_rate']):.2f} % ({r['wrong_merges']})")
        md.append(f"| {label} | " + " | ".join(cells[(m, s)] for m in ("NT = 3", "NT = 4")
                                             for s in (1, 2, 3)) + f" | {wrong_all} | {placed_wrong} |")
open("docs/evaluation/ideas.md.tmp", "w").write("\n".join(md) + "\n")
with open("docs/evaluation/ideas.csv.tmp", "w", newline="") as f:
    csv.writer(f).writerows(out)
PY
mv docs/evaluation/ideas.md.tmp docs/evaluation/ideas.md
mv docs/evaluation/ideas.csv.tmp docs/evaluation/ideas.csv
echo "wrote docs/evaluation/ideas.md and .csv (${total} runs)" >&2
