#!/usr/bin/env bash
# The main job: builds fleetmap and runs a simulated fleet on localhost over
# Cyclone DDS (loopback only, config/cyclonedds-localhost.xml): one merger and
# one agent per tour of the symmetric room walked in long tours
# (config/scenarios/room_tours.txtpb), each its own process, every agent
# running Channel-SLAM in its own unknown frame at 20x real time and
# publishing its map; the merger aligns and fuses them. Prints a summary per
# agent (verdict, V_ratio, error against the simulator's truth) and writes
# out/fleet/merged.fmap, merged.png, summary.json and logs/.
#   scripts/demo.sh [extra fleetmap fleet flags, e.g. --agents 4 --rate 5, or
#                    --scenario config/scenarios/symmetric_room.txtpb (the
#                    room's single walks of thesis Fig. 4.3)]
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh build >/dev/null
# The room's tours unless the flags name another scenario: agents that map
# the room for a while share enough of it to be merged; on its single walks
# the cautious merger keeps the anchor alone (README, "What to expect").
scenario=(--scenario config/scenarios/room_tours.txtpb)
# The shipped merger with its global frame pinned to agent01's (as in
# scripts/run-fleet-sweep.sh), unless the flags name a merger config: left
# unset, the anchor is whichever agent first has nt reliable transmitters,
# which depends on timing, and how much merges depends on the anchor.
merger_config=$(mktemp --suffix=.txtpb)
trap 'rm -f "$merger_config"' EXIT
{ cat config/merger.txtpb; echo 'anchor_agent_id: "agent01"'; } >"$merger_config"
merger=(--merger-config "$merger_config")
for arg in "$@"; do
  case "$arg" in
    --scenario | --scenario=*) scenario=() ;;
    --merger-config | --merger-config=*) merger=() ;;
  esac
done
build/tools/fleetmap fleet "${scenario[@]}" "${merger[@]}" --out out/fleet \
  --partition "fleetmap-demo-$$" "$@"
