#!/usr/bin/env bash
# The main job: builds fleetmap and runs a simulated fleet on localhost over
# Cyclone DDS (loopback only, config/cyclonedds-localhost.xml): one merger and
# one agent per track of the symmetric room (config/scenarios), each its own
# process, every agent running Channel-SLAM in its own unknown frame at 20x
# real time and publishing its map; the merger aligns and fuses them. Prints
# a summary per agent (verdict, V_ratio, error against the simulator's truth)
# and writes out/fleet/merged.fmap, merged.png, summary.json and logs/.
#   scripts/demo.sh [extra fleetmap fleet flags, e.g. --agents 4 --rate 5, or
#                    --scenario config/scenarios/office_floor.txtpb]
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh build >/dev/null
# The symmetric room unless the flags name another scenario.
scenario=(--scenario config/scenarios/symmetric_room.txtpb)
for arg in "$@"; do
  case "$arg" in --scenario | --scenario=*) scenario=() ;; esac
done
build/tools/fleetmap fleet "${scenario[@]}" --out out/fleet --partition "fleetmap-demo-$$" "$@"
