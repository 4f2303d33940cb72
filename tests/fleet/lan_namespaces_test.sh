#!/usr/bin/env bash
# A fleet on three hosts of one LAN, with the LAN variant of the Cyclone DDS
# configuration that docs/dds.md documents: a merger on one host, an agent on
# each of two others. The hosts are network namespaces of this machine
# (ip netns), each with one interface lan0 on a bridge in a fourth namespace,
# so nothing is sent outside them; every process runs in its namespace, where
# loopback cannot reach the others: what the agents and the merger exchange
# crosses the bridge. Checks that the second agent's map is merged onto the
# first's (the anchor) and that both agents received the merged map and the
# merger's report. Everything started is stopped and the namespaces removed,
# also on failure.
#
#   tests/fleet/lan_namespaces_test.sh MERGER_BIN AGENT_BIN [WORK_DIR]
#
# Needs root and ip netns (iproute2); exits 77 (skipped) without them.
set -euo pipefail
if (($# < 2)); then
  echo "usage: $0 MERGER_BIN AGENT_BIN [WORK_DIR]" >&2
  exit 2
fi
merger_bin=$1
agent_bin=$2
root=$(cd "$(dirname "$0")/../.." && pwd)
for bin in "$merger_bin" "$agent_bin"; do
  [[ -x $bin ]] || { echo "$0: $bin: not an executable" >&2; exit 2; }
done
if [[ $(id -u) != 0 ]] || ! command -v ip >/dev/null; then
  echo "$0: skipped: needs root and ip (iproute2) for network namespaces" >&2
  exit 77
fi

# Names unique to this run: namespaces fleetmap-lan-PID-*, interfaces
# (at most 15 characters) fmPID*.
tag="fm$$"
prefix="fleetmap-lan-$$"
sw="$prefix-sw"
hosts=("$prefix-a" "$prefix-b" "$prefix-c")
# Namespaces an earlier run of this test left behind when it was killed
# (SIGKILL leaves no time for the cleanup below): their PID is gone.
for ns in $(ip netns list 2>/dev/null | awk '{print $1}' | grep -E '^fleetmap-lan-[0-9]+-' || true); do
  pid=${ns#fleetmap-lan-}
  pid=${pid%%-*}
  kill -0 "$pid" 2>/dev/null || ip netns del "$ns" 2>/dev/null || true
done
addresses=(10.213.77.1 10.213.77.2 10.213.77.3)
work=${3:-$(mktemp -d)}
mkdir -p "$work"
# A run starts from nothing (the merger would restore an earlier run's state).
rm -rf "$work/state" "$work"/*.log "$work/cyclonedds-lan.xml" "$work/netns.err"
pids=()
made=()

cleanup() {  # the processes started (by PID: ip netns exec execs them), then the hosts
  local pid ns i
  for pid in "${pids[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do
    for ((i = 0; i < 50; i++)); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$pid" 2>/dev/null || true
    wait "$pid" 2>/dev/null || true
  done
  for ns in "${made[@]}"; do ip netns del "$ns" 2>/dev/null || true; done
}
trap cleanup EXIT

fail() {
  echo "FAIL: $*" >&2
  for f in "$work"/*.log; do
    echo "----- $f" >&2
    tail -n 30 "$f" >&2
  done
  exit 1
}

# A machine that cannot make the namespaces, the bridge or the veth pairs
# skips the test (its setup, not fleetmap, failed), naming what failed.
try() {
  "$@" 2>>"$work/netns.err" || {
    echo "$0: skipped: cannot set up the hosts: $*: $(tail -n 1 "$work/netns.err")" >&2
    exit 77
  }
}
try ip netns add "$sw"
made+=("$sw")
try ip -n "$sw" link add br0 type bridge
# Flood multicast (SPDP discovery) to every port instead of learning groups.
try ip -n "$sw" link set br0 type bridge mcast_snooping 0
try ip -n "$sw" link set br0 up
for i in "${!hosts[@]}"; do
  ns=${hosts[$i]}
  try ip netns add "$ns"
  made+=("$ns")
  # One veth pair per host: lan0 in the host, its peer on the bridge.
  try ip link add "${tag}h$i" type veth peer name "${tag}s$i"
  try ip link set "${tag}h$i" netns "$ns"
  try ip link set "${tag}s$i" netns "$sw"
  try ip -n "$ns" link set "${tag}h$i" name lan0
  try ip -n "$ns" addr add "${addresses[$i]}/24" dev lan0
  try ip -n "$ns" link set lan0 up
  try ip -n "$ns" link set lo up
  try ip -n "$sw" link set "${tag}s$i" master br0
  try ip -n "$sw" link set "${tag}s$i" up
done

# The documented LAN variant, its interface set to lan0.
xml="$work/cyclonedds-lan.xml"
sed -n '/<!-- lan-config:begin -->/,/<!-- lan-config:end -->/p' "$root/docs/dds.md" |
  sed '1,2d;$d' | sed '$d' | sed 's/<NetworkInterface name="eth0"\/>/<NetworkInterface name="lan0"\/>/' \
  >"$xml"
grep -q '<NetworkInterface name="lan0"/>' "$xml" || fail "no interface to set in docs/dds.md's LAN variant"
grep -q '<AllowMulticast>spdp</AllowMulticast>' "$xml" || fail "docs/dds.md's LAN variant changed"

domain=71
partition="lan-$tag"
run_in() {  # NS LOG COMMAND...: runs COMMAND in the namespace, in the background
  local ns=$1 log=$2
  shift 2
  ip netns exec "$ns" env CYCLONEDDS_URI="file://$xml" "$@" >"$log" 2>&1 &
  pids+=($!)
}

run_in "${hosts[0]}" "$work/merger.log" "$merger_bin" --config "$root/config/merger.txtpb" \
  --domain "$domain" --partition "$partition" --anchor agent01 --state-dir "$work/state"
agent_pids=()
for i in 1 2; do
  run_in "${hosts[$i]}" "$work/agent0$i.log" "$agent_bin" --config "$root/config/agent.txtpb" \
    --scenario "$root/config/scenarios/room_tours.txtpb" --track "$i" --agent-id "agent0$i" \
    --rate 20 --wait-for-merge 30 --domain "$domain" --partition "$partition"
  agent_pids+=($!)
done

# The agents end by themselves once their last revision is reported on (or
# after --wait-for-merge); 64-66 s of tour at 20x real time.
deadline=$((SECONDS + 120))
for pid in "${agent_pids[@]}"; do
  while kill -0 "$pid" 2>/dev/null; do
    ((SECONDS < deadline)) || fail "an agent still runs after 120 s"
    sleep 0.5
  done
  wait "$pid" || fail "an agent exited with status $?"
done
kill -0 "${pids[0]}" 2>/dev/null || fail "the merger is gone"

grep -q "agent01: revision [0-9]* anchor" "$work/agent01.log" ||
  fail "agent01 was not reported the anchor"
grep -q "agent02: revision [0-9]* merged" "$work/agent02.log" ||
  fail "agent02 was not reported merged"
for i in 1 2; do
  grep -q "agent0$i: agreement with merged map revision" "$work/agent0$i.log" ||
    fail "agent0$i never received the merged map"
done
grep -qF "CYCLONEDDS_URI=file://$xml" "$work/merger.log" ||
  fail "the merger did not run with the LAN variant"
echo "PASS: merger on ${addresses[0]}, agents on ${addresses[1]} and ${addresses[2]}:" \
  "$(grep -o 'agent02: revision [0-9]* merged.*' "$work/agent02.log" | head -1)"
