#!/usr/bin/env bash
# The installed tree (docs/install.md): `cmake --install BUILD --prefix P`
# into a temporary prefix, then the installed binaries, run from a directory
# outside the source and build trees, must find everything in P: their
# version and configuration directory, the default scenario and configs of
# `fleetmap fleet`, the agent and merger binaries beside it, and the loopback
# DDS configuration; a short fleet (two agents, DDS domain 61, its own
# partition) must run to the end.
#   tests/scripts/install_test.sh BUILD_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
prefix=$tmp/prefix
config=$prefix/share/fleetmap/config
fail() { echo "install_test: $*" >&2; exit 1; }

cmake --install "$build" --prefix "$prefix" > "$tmp/install.log"
for f in bin/fleetmap bin/fleetmap-agent bin/fleetmap-merger share/fleetmap/config/merger.txtpb \
         share/fleetmap/config/cyclonedds-localhost.xml \
         share/fleetmap/config/scenarios/symmetric_room.txtpb share/fleetmap/idl/fleetmap.idl \
         share/doc/fleetmap/README.md; do
  [ -e "$prefix/$f" ] || fail "$f is not installed"
done

mkdir "$tmp/elsewhere"
cd "$tmp/elsewhere"
for b in fleetmap fleetmap-agent fleetmap-merger; do
  "$prefix/bin/$b" --version > "$tmp/version"
  grep -qx "$b [0-9.]*" "$tmp/version" || fail "$b --version: $(cat "$tmp/version")"
  grep -qx "configuration: $config" "$tmp/version" ||
    fail "$b --version does not name $config: $(cat "$tmp/version")"
done

# CYCLONEDDS_URI unset: the binaries must use the installed loopback config.
env -u CYCLONEDDS_URI timeout 300 "$prefix/bin/fleetmap" fleet --agents 2 --rate 0 --domain 61 \
  --partition "install-test-$$" -o out > "$tmp/fleet.out" 2> "$tmp/fleet.err" ||
  fail "the installed fleet failed: $(tail -5 "$tmp/fleet.err")"
python3 - "$prefix" out/summary.json <<'PY'
import json, sys
prefix, path = sys.argv[1], sys.argv[2]
s = json.load(open(path))
want = {
    "scenario": f"{prefix}/share/fleetmap/config/scenarios/symmetric_room.txtpb",
    "agent_config": f"{prefix}/share/fleetmap/config/agent.txtpb",
    "agent_bin": f"{prefix}/bin/fleetmap-agent",
    "merger_bin": f"{prefix}/bin/fleetmap-merger",
}
for key, value in want.items():
    if s.get(key) != value:
        sys.exit(f"install_test: summary.json {key} is {s.get(key)!r}, not {value!r}")
if len(s["agents"]) != 2 or s["agents_merged"] < 1:
    sys.exit(f"install_test: the fleet ended with {s['agents_merged']} of {len(s['agents'])} merged")
PY
grep -q "CYCLONEDDS_URI=file://$config/cyclonedds-localhost.xml" out/logs/merger.log ||
  fail "the merger did not use the installed DDS config: $(grep -m1 CYCLONEDDS out/logs/merger.log)"
echo "install_test: the installed tree in $prefix runs from $tmp/elsewhere"
