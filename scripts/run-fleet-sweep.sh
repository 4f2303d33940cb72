#!/usr/bin/env bash
# Runs the simulated fleet of the symmetric room (fleetmap fleet, every agent
# a process, DDS on loopback) under several merger settings and writes what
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
)
{
  echo "# The simulated fleet under several merger settings"
  echo
  echo "Regenerate with \`scripts/run-fleet-sweep.sh\` ($(date -u +%F), seed 1, symmetric room,"
  echo "14 agents at 20x real time, anchor agent01 unless named). A merge is *wrong* when the agent's"
  echo "map is placed more than 2 m from the truth on average over its track (the bound"
  echo "of the success criterion of thesis 4.2). See [../fleet.md](../fleet.md)."
  echo
  echo "| setting | agents merged (of 14, anchor included) | wrong merges |"
  echo "|---|---:|---:|"
} > "$tmp/table.md"
i=0
for s in "${settings[@]}"; do
  name=${s%%|*}
  body=${s#*|}
  config="$tmp/merger$i.txtpb"
  if [ "${body%% *}" = shipped ]; then
    anchor=${body#shipped}
    anchor=${anchor# }
    { cat config/merger.txtpb; echo "anchor_agent_id: \"${anchor:-agent01}\""; } > "$config"
  else
    echo "anchor_agent_id: \"agent01\" reject_ambiguous: true $body" > "$config"
  fi
  echo "fleet sweep: $name" >&2
  build/tools/fleetmap fleet --out "$tmp/fleet$i" --partition "sweep-$$-$i" --merger-config "$config" \
    > "$tmp/out$i.txt" 2>/dev/null
  python3 - "$tmp/fleet$i/summary.json" "$name" >> "$tmp/table.md" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
print(f"| {sys.argv[2]} | {s['agents_merged']} | {s['wrong_merges']} |")
PY
  # Pictures of the shipped setting and of the strict one without the
  # informative minimum, whose wrong merges show outside the room.
  [ "$i" = 0 ] && cp "$tmp/fleet$i/merged.png" docs/images/fleet_merged.png
  [ "$i" = 3 ] && cp "$tmp/fleet$i/merged.png" docs/images/fleet_merged_loose.png
  i=$((i + 1))
done
mkdir -p docs/evaluation
cp "$tmp/table.md" "$out"
cat "$out"
