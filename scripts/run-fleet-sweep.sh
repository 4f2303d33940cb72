#!/usr/bin/env bash
# Runs the simulated fleet of the symmetric room and of the office floor
# (one walk per agent, and long tours: six on the floor, 14 in the room)
# (fleetmap fleet, every agent a process, DDS on loopback) under several
# merger settings and writes what
# each merged, and how much of it wrongly (placed > 2 m from the simulator's
# truth), to docs/evaluation/fleet_sweep.md, and two of the merged maps to
# docs/images/fleet_merged{,_loose}.png. About 15 s per setting.
#   scripts/run-fleet-sweep.sh
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh build >/dev/null
out=docs/evaluation/fleet_sweep.md
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# The merger's matching as shipped before (config/merger.txtpb with its
# matching block replaced, "with-matching BLOCK"): until 2026-12-24
# config/matching-separated-clear.txtpb; until 2026-12-18 the
# informative options (config/matching-informative.txtpb); until 2026-12-17
# without the outsupported rule and without informative_by_base_rate.
informative='matching { association_distance_m: 2.0 accept_first_without_overlap: false min_common_cells: 3 min_informative_cells: 6 informative_by_base_rate: true v_threshold: 0.1 outsupported_distance_m: 2.0 }'
no_base_rate='matching { association_distance_m: 2.0 accept_first_without_overlap: false min_common_cells: 3 min_informative_cells: 6 v_threshold: 0.1 outsupported_distance_m: 2.0 }'
until_17='matching { association_distance_m: 2.0 accept_first_without_overlap: false min_common_cells: 3 min_informative_cells: 6 v_threshold: 0.1 }'
strict='matching { association_distance_m: 2.0 accept_first_without_overlap: false min_common_cells: 3 v_threshold: 0.1 }'
# Until 2026-12-24: config/matching-separated-clear.txtpb, read from the file.
separated_clear="matching { $(grep -v '^#' config/matching-separated-clear.txtpb | tr '\n' ' ' | sed 's/ *$//') }"
# Ours, for evaluation until now: config/matching-rays.txtpb (docs/evaluation.md,
# "Idea tried: the rays' halves"), read from the file.
rays="matching { $(grep -v '^#' config/matching-rays.txtpb | tr '\n' ' ' | sed 's/ *$//') }"
# ... and config/matching-rays-observed.txtpb (docs/evaluation.md, "Idea
# tried: an observed overlap for the rays").
rays_observed="matching { $(grep -v '^#' config/matching-rays-observed.txtpb | tr '\n' ' ' | sed 's/ *$//') }"
area='ambiguity_distance_m: 2.0 matching { association_distance_m: 2.0 accept_first_without_overlap: false min_common_cells: 3 min_informative_cells: 6 informative_by_base_rate: true v_threshold: 0.1 outsupported_distance_m: 2.0 area_weighted_move: true }'
area_clear='ambiguity_distance_m: 2.0 matching { association_distance_m: 2.0 accept_first_without_overlap: false min_common_cells: 3 min_informative_cells: 6 informative_by_base_rate: true v_threshold: 0.1 outsupported_distance_m: 2.0 area_weighted_move: true association_margin: 1.5 duplicate_distance_m: 3.0 }'
# label|body ("shipped": config/merger.txtpb; "with-matching BLOCK": it
# with its matching block replaced; else a merger config of its own)|scene
# (default symmetric_room)|anchor (default agent01)|picture to keep
settings=(
  "shipped config/merger.txtpb|shipped|||fleet_merged.png"
  "shipped config/merger.txtpb, anchor agent12|shipped||agent12"
  "config/matching-separated-clear.txtpb (shipped until 2026-12-24)|with-matching $separated_clear"
  "config/matching-rays.txtpb|with-matching $rays"
  "config/matching-rays-observed.txtpb|with-matching $rays_observed"
  "config/matching-informative.txtpb (shipped until 2026-12-18)|with-matching $informative"
  "thesis check stage (matching.txtpb defaults)|matching { }"
  "strict matching, no informative minimum|$strict|||fleet_merged_loose.png"
  "strict, min_informative_cells 1|matching { association_distance_m: 2.0 accept_first_without_overlap: false min_common_cells: 3 v_threshold: 0.1 min_informative_cells: 1 }"
  "strict, min_informative_cells 2|matching { association_distance_m: 2.0 accept_first_without_overlap: false min_common_cells: 3 v_threshold: 0.1 min_informative_cells: 2 }"
  "strict, min_informative_cells 3 (shipped until 2026-12-13)|matching { association_distance_m: 2.0 accept_first_without_overlap: false min_common_cells: 3 v_threshold: 0.1 min_informative_cells: 3 }"
  "strict, 0.5 m hexagons, min_informative_cells 3|hex_side_m: 0.5 matching { association_distance_m: 2.0 accept_first_without_overlap: false min_common_cells: 3 v_threshold: 0.1 min_informative_cells: 3 }"
  "informative (until 2026-12-18) + area_weighted_move|$area"
  "informative (until 2026-12-18) + area_weighted_move, association_margin 1.5, duplicate_distance_m 3|$area_clear"
  "shipped config/merger.txtpb|shipped|office_floor"
  "config/matching-separated-clear.txtpb (shipped until 2026-12-24)|with-matching $separated_clear|office_floor"
  "config/matching-rays.txtpb|with-matching $rays|office_floor"
  "config/matching-rays-observed.txtpb|with-matching $rays_observed|office_floor"
  "config/matching-informative.txtpb (shipped until 2026-12-18)|with-matching $informative|office_floor"
  "without outsupported_distance_m (shipped until 2026-12-17)|with-matching $until_17|office_floor"
  "shipped config/merger.txtpb, anchor agent02|shipped|office_floor|agent02"
  "config/matching-informative.txtpb (shipped until 2026-12-18), anchor agent02|with-matching $informative|office_floor|agent02"
  "without outsupported_distance_m (shipped until 2026-12-17), anchor agent02|with-matching $until_17|office_floor|agent02|fleet_office_no_outsupported.png"
  "strict matching, no informative minimum|$strict|office_floor"
  "informative (until 2026-12-18) + area_weighted_move|$area|office_floor"
  "informative (until 2026-12-18) + area_weighted_move, association_margin 1.5, duplicate_distance_m 3|$area_clear|office_floor"
  # The office floor walked in six long tours (docs/evaluation.md, "Long walks").
  "shipped config/merger.txtpb|shipped|office_tours"
  "config/matching-separated-clear.txtpb (shipped until 2026-12-24)|with-matching $separated_clear|office_tours"
  "config/matching-rays.txtpb|with-matching $rays|office_tours"
  "config/matching-rays-observed.txtpb|with-matching $rays_observed|office_tours"
  "config/matching-informative.txtpb (shipped until 2026-12-18)|with-matching $informative|office_tours"
  "informative (until 2026-12-18) + area_weighted_move|$area|office_tours"
  "strict matching, no informative minimum|$strict|office_tours"
  # The symmetric room walked in 14 long tours (docs/evaluation.md, "The room
  # walked in long tours").
  "shipped config/merger.txtpb|shipped|room_tours"
  "config/matching-separated-clear.txtpb (shipped until 2026-12-24)|with-matching $separated_clear|room_tours"
  "config/matching-rays.txtpb|with-matching $rays|room_tours"
  "config/matching-rays-observed.txtpb|with-matching $rays_observed|room_tours"
  "config/matching-informative.txtpb (shipped until 2026-12-18)|with-matching $informative|room_tours"
  "config/matching-informative.txtpb without informative_by_base_rate (shipped until 2026-12-18)|with-matching $no_base_rate|room_tours"
  "strict matching, no informative minimum|$strict|room_tours"
)
{
  echo "# The simulated fleet under several merger settings"
  echo
  echo "Regenerate with \`scripts/run-fleet-sweep.sh\` ($(date -u +%F), seed 1, every track of the"
  echo "scene an agent at 20x real time, anchor agent01 unless named). A merge is *wrong* when the agent's"
  echo "map is placed more than 2 m from the truth on average over its track (the bound"
  echo "of the success criterion of thesis 4.2). See [../fleet.md](../fleet.md)."
  echo
  echo "| scene | setting | agents merged (anchor included) | wrong merges |"
  echo "|---|---|---:|---:|"
} > "$tmp/table.md"
i=0
for s in "${settings[@]}"; do
  IFS='|' read -r name body scene anchor picture <<< "$s"
  scene=${scene:-symmetric_room}
  anchor=${anchor:-agent01}
  config="$tmp/merger$i.txtpb"
  if [ "$body" = shipped ]; then
    { cat config/merger.txtpb; echo "anchor_agent_id: \"$anchor\""; } > "$config"
  elif [ "${body%% *}" = with-matching ]; then
    { sed '/^matching {/,/^}/d' config/merger.txtpb; echo "${body#with-matching }"
      echo "anchor_agent_id: \"$anchor\""; } > "$config"
  else
    echo "anchor_agent_id: \"$anchor\" reject_ambiguous: true $body" > "$config"
  fi
  echo "fleet sweep: $scene: $name" >&2
  build/tools/fleetmap fleet --scenario "config/scenarios/$scene.txtpb" --out "$tmp/fleet$i" \
    --partition "sweep-$$-$i" --merger-config "$config" > "$tmp/out$i.txt" 2>/dev/null
  python3 - "$tmp/fleet$i/summary.json" "$name" "$scene" >> "$tmp/table.md" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
print(f"| {sys.argv[3]} | {sys.argv[2]} | {s['agents_merged']} of {len(s['agents'])} | {s['wrong_merges']} |")
PY
  # The pictures: the shipped setting, the strict one without the
  # informative minimum (its wrong merges show outside the room), the office
  # floor before the outsupported rule.
  [ -n "$picture" ] && cp "$tmp/fleet$i/merged.png" "docs/images/$picture"
  i=$((i + 1))
done
mkdir -p docs/evaluation
cp "$tmp/table.md" "$out"
cat "$out"
