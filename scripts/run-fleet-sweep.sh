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
settings=(
  "shipped config/merger.txtpb|shipped"
  "shipped config/merger.txtpb, anchor agent12|shipped agent12"
  "thesis check stage (matching.txtpb defaults)|matching { }"
  "strict matching, no informative minimum|matching { association_distance_m: 2.0 accept_first_without_overlap: false min_common_cells: 3 v_threshold: 0.1 }"
  "strict, min_informative_cells 1|matching { association_distance_m: 2.0 accept_first_without_overlap: false min_common_cells: 3 v_threshold: 0.1 min_informative_cells: 1 }"
  "strict, min_informative_cells 2|matching { association_distance_m: 2.0 accept_first_without_overlap: false min_common_cells: 3 v_threshold: 0.1 min_informative_cells: 2 }"
  "strict, min_informative_cells 3 (shipped until 2026-12-13)|matching { association_distance_m: 2.0 accept_first_without_overlap: false min_common_cells: 3 v_threshold: 0.1 min_informative_cells: 3 }"
  "strict, 0.5 m hexagons, min_informative_cells 3|hex_side_m: 0.5 matching { association_distance_m: 2.0 accept_first_without_overlap: false min_common_cells: 3 v_threshold: 0.1 min_informative_cells: 3 }"
  "shipped config/merger.txtpb|shipped|office_floor"
  "shipped without outsupported_distance_m (until 2026-12-17)|shipped-no-outsupported|office_floor"
  "shipped config/merger.txtpb, anchor agent02|shipped agent02|office_floor"
  "shipped without outsupported_distance_m (until 2026-12-17), anchor agent02|shipped-no-outsupported agent02|office_floor"
  "strict matching, no informative minimum|matching { association_distance_m: 2.0 accept_first_without_overlap: false min_common_cells: 3 v_threshold: 0.1 }|office_floor"
  "shipped + area_weighted_move|ambiguity_distance_m: 2.0 matching { association_distance_m: 2.0 accept_first_without_overlap: false min_common_cells: 3 min_informative_cells: 6 informative_by_base_rate: true v_threshold: 0.1 outsupported_distance_m: 2.0 area_weighted_move: true }"
  "shipped + area_weighted_move, association_margin 1.5, duplicate_distance_m 3|ambiguity_distance_m: 2.0 matching { association_distance_m: 2.0 accept_first_without_overlap: false min_common_cells: 3 min_informative_cells: 6 informative_by_base_rate: true v_threshold: 0.1 outsupported_distance_m: 2.0 area_weighted_move: true association_margin: 1.5 duplicate_distance_m: 3.0 }"
  "shipped + area_weighted_move|ambiguity_distance_m: 2.0 matching { association_distance_m: 2.0 accept_first_without_overlap: false min_common_cells: 3 min_informative_cells: 6 informative_by_base_rate: true v_threshold: 0.1 outsupported_distance_m: 2.0 area_weighted_move: true }|office_floor"
  "shipped + area_weighted_move, association_margin 1.5, duplicate_distance_m 3|ambiguity_distance_m: 2.0 matching { association_distance_m: 2.0 accept_first_without_overlap: false min_common_cells: 3 min_informative_cells: 6 informative_by_base_rate: true v_threshold: 0.1 outsupported_distance_m: 2.0 area_weighted_move: true association_margin: 1.5 duplicate_distance_m: 3.0 }|office_floor"
  # The office floor walked in six long tours (docs/evaluation.md, "Long walks").
  "shipped config/merger.txtpb|shipped|office_tours"
  "shipped + area_weighted_move|ambiguity_distance_m: 2.0 matching { association_distance_m: 2.0 accept_first_without_overlap: false min_common_cells: 3 min_informative_cells: 6 informative_by_base_rate: true v_threshold: 0.1 outsupported_distance_m: 2.0 area_weighted_move: true }|office_tours"
  "strict matching, no informative minimum|matching { association_distance_m: 2.0 accept_first_without_overlap: false min_common_cells: 3 v_threshold: 0.1 }|office_tours"
  # The symmetric room walked in 14 long tours (docs/evaluation.md, "The room
  # walked in long tours").
  "shipped config/merger.txtpb|shipped|room_tours"
  "shipped without informative_by_base_rate (until 2026-12-18)|shipped-no-base-rate|room_tours"
  "strict matching, no informative minimum|matching { association_distance_m: 2.0 accept_first_without_overlap: false min_common_cells: 3 v_threshold: 0.1 }|room_tours"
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
  IFS='|' read -r name body scene <<< "$s"
  scene=${scene:-symmetric_room}
  config="$tmp/merger$i.txtpb"
  if [ "${body%% *}" = shipped-no-outsupported ]; then
    anchor=${body#shipped-no-outsupported}
    anchor=${anchor# }
    # As shipped until 2026-12-17: neither the outsupported rule nor
    # informative_by_base_rate (2026-12-18).
    { grep -v -e outsupported_distance_m -e informative_by_base_rate config/merger.txtpb
      echo "anchor_agent_id: \"${anchor:-agent01}\""; } > "$config"
  elif [ "${body%% *}" = shipped-no-base-rate ]; then
    { grep -v informative_by_base_rate config/merger.txtpb; echo 'anchor_agent_id: "agent01"'; } > "$config"
  elif [ "${body%% *}" = shipped ]; then
    anchor=${body#shipped}
    anchor=${anchor# }
    { cat config/merger.txtpb; echo "anchor_agent_id: \"${anchor:-agent01}\""; } > "$config"
  else
    echo "anchor_agent_id: \"agent01\" reject_ambiguous: true $body" > "$config"
  fi
  echo "fleet sweep: $scene: $name" >&2
  build/tools/fleetmap fleet --scenario "config/scenarios/$scene.txtpb" --out "$tmp/fleet$i" \
    --partition "sweep-$$-$i" --merger-config "$config" > "$tmp/out$i.txt" 2>/dev/null
  python3 - "$tmp/fleet$i/summary.json" "$name" "$scene" >> "$tmp/table.md" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
print(f"| {sys.argv[3]} | {sys.argv[2]} | {s['agents_merged']} of {len(s['agents'])} | {s['wrong_merges']} |")
PY
  # Pictures of the shipped setting and of the strict one without the
  # informative minimum, whose wrong merges show outside the room.
  [ "$i" = 0 ] && cp "$tmp/fleet$i/merged.png" docs/images/fleet_merged.png
  [ "$i" = 3 ] && cp "$tmp/fleet$i/merged.png" docs/images/fleet_merged_loose.png
  # ... and of the office floor before the outsupported rule.
  [ "$i" = 11 ] && cp "$tmp/fleet$i/merged.png" docs/images/fleet_office_no_outsupported.png
  i=$((i + 1))
done
mkdir -p docs/evaluation
cp "$tmp/table.md" "$out"
cat "$out"
