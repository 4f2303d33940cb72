#!/usr/bin/env bash
# Agents and the merger on several hosts of one LAN (README, docs/dds.md "For
# a real LAN"), emulated with Linux network namespaces: one namespace per
# host, each with an interface eth0 (a veth pair) plugged into a bridge in a
# namespace of its own, addresses 10.201.0.x/24, nothing else (their lo
# cannot reach another's). Every process uses the documented LAN variant of
# the Cyclone DDS configuration, taken verbatim from docs/dds.md (multicast
# discovery on eth0, 1400-byte datagrams): the merger on one host, the
# Channel-SLAM agents agent01 and agent02 (tours 1 and 2 of the room's tours,
# which the merger fuses) on two others, the GNSS agent walker1 (city block)
# on a fourth; `fleetmap watch --until-finished` on a fifth must get every
# report, the settled merged map holding both Channel-SLAM agents and the
# merged occupancy holding the walker's last revision; the merger must then
# stop cleanly on SIGTERM. Nothing leaves the namespaces; they, their links
# and the processes started here are removed on exit, also on failure.
#
# With OUTAGE_S > 0 (4 to 99), agent02's host loses its link for that long
# while agent02 publishes: the merger must log it gone within OUTAGE_S (no
# status for 3 s, or DDS liveliness lost) and alive again after, watch must
# show it silent and then back, and the fleet must end the same.
#
# Needs root (ip netns); exits 77 (skipped) where namespaces cannot be made.
#   tests/scripts/lan_test.sh BUILD_DIR DOMAIN [OUTAGE_S]
set -euo pipefail
build=$(cd "$1" && pwd)
domain=$2
outage=${3:-0}
case $outage in
  0 | [4-9] | [1-9][0-9]) ;;
  *) echo "lan_test: OUTAGE_S is $outage: 0 (none) or 4 to 99 seconds" >&2; exit 2 ;;
esac
src=$(cd "$(dirname "$0")/../.." && pwd)
tag=fm$$
lan=${tag}lan
hosts=(merger agent01 agent02 walker1 watch)
tmp=$(mktemp -d)
pids=()
namespaces=()
cleanup() {
  set +e  # remove everything, whatever fails on the way
  for pid in "${pids[@]}"; do [ -n "$pid" ] && kill "$pid" 2> /dev/null; done
  for pid in "${pids[@]}"; do [ -n "$pid" ] && wait "$pid" 2> /dev/null; done
  for ns in "${namespaces[@]}"; do ip netns del "$ns" 2> /dev/null; done
  rm -rf "$tmp"
}
trap cleanup EXIT
trap "exit 143" TERM INT  # so that cleanup runs when ctest or a user stops it
fail() {
  echo "lan_test: $*" >&2
  for log in "$tmp"/*.log; do
    [ -e "$log" ] && { echo "--- $(basename "$log") (last lines)" >&2; tail -15 "$log" >&2; }
  done
  exit 1
}

if [ "$(id -u)" != 0 ] || ! ip netns add "$lan" 2> "$tmp/netns.err"; then
  echo "lan_test: skipped: cannot make network namespaces here (needs root): $(cat "$tmp/netns.err")"
  exit 77
fi
namespaces+=("$lan")
in_ns() { local ns=$1; shift; ip netns exec "$ns" "$@"; }
in_ns "$lan" ip link add br0 type bridge mcast_snooping 0
in_ns "$lan" ip link set br0 up
i=0
for host in "${hosts[@]}"; do
  i=$((i + 1))
  ns=$tag$host
  ip netns add "$ns"
  namespaces+=("$ns")
  # Both ends are made inside the namespaces: the root namespace never holds them.
  in_ns "$lan" ip link add "port$i" type veth peer name eth0 netns "$ns"
  in_ns "$lan" ip link set "port$i" master br0 up
  in_ns "$ns" ip addr add "10.201.0.$i/24" dev eth0
  in_ns "$ns" ip link set eth0 up
  in_ns "$ns" ip link set lo up
  # The DDS configuration below names eth0 and allows multicast: only ever
  # inside a namespace that holds nothing but lo and this veth.
  links=$(in_ns "$ns" ip -o link show | awk -F': ' '{print $2}' | cut -d@ -f1 | sort | tr '\n' ' ')
  [ "$links" = "eth0 lo " ] || fail "namespace $ns holds links '$links', not only eth0 and lo"
  in_ns "$ns" ip -d link show eth0 | grep -q veth || fail "eth0 of $ns is not a veth"
done

# The documented LAN configuration, as a user saves it (interface eth0).
python3 - "$src/docs/dds.md" "$tmp/cyclonedds-lan.xml" <<'PY'
import sys
doc = open(sys.argv[1]).read()
begin = doc.index("<!-- lan-config:begin -->\n```xml\n") + len("<!-- lan-config:begin -->\n```xml\n")
end = doc.index("```\n<!-- lan-config:end -->")
xml = doc[begin:end]
assert '<NetworkInterface name="eth0"/>' in xml, "the LAN variant no longer names eth0"
open(sys.argv[2], "w").write(xml)
PY
uri=file://$tmp/cyclonedds-lan.xml
partition=lan-test-$$
run_on() {  # run_on HOST LOG COMMAND...: starts COMMAND on HOST in the background
  local host=$1 log=$2
  shift 2
  ip netns exec "$tag$host" env CYCLONEDDS_URI="$uri" "$@" > "$tmp/$log" 2>&1 &
  pids+=($!)
}
run_on merger merger.log "$build/merger/fleetmap-merger" --domain "$domain" --partition "$partition" \
  --anchor agent01 --state-dir "$tmp/merger-state"
# With an outage, agent02 runs 4 times faster than real time (its tour takes
# about 10 s) instead of as fast as it can, so that its link can be cut while
# it publishes.
for track in 1 2; do
  rate=0
  [ "$track" = 2 ] && [ "$outage" != 0 ] && rate=4
  run_on "agent$(printf %02d $track)" "agent$track.log" "$build/agent/fleetmap-agent" \
    --scenario "$src/config/scenarios/room_tours.txtpb" --track "$track" \
    --agent-id "agent$(printf %02d $track)" --rate "$rate" --publish-period 3 \
    --wait-for-merge 120 --domain "$domain" --partition "$partition"
done
run_on walker1 walker1.log "$build/agent/fleetmap-agent" --gnss-scene \
  "$src/config/gnss/city_block.txtpb" --gnss-receiver walker1 --rate 60 --wait-for-merge 60 \
  --domain "$domain" --partition "$partition"
run_on watch watch.log "$build/tools/fleetmap" watch --domain "$domain" --partition "$partition" \
  -o "$tmp/watched" --until-finished --timeout 150

watch_started=$SECONDS
watch_seconds() {  # watch_seconds T: $SECONDS value T on watch's clock (its lines' [s])
  echo $(($1 - watch_started))
}
wait_for_log() {  # wait_for_log LOG TEXT SECONDS: until LOG holds TEXT
  local deadline=$((SECONDS + $3))
  until grep -q "$2" "$tmp/$1"; do
    [ "$SECONDS" -lt "$deadline" ] || fail "no '$2' in $1 within $3 s"
    sleep 0.2
  done
}
if [ "$outage" != 0 ]; then
  # agent02's host loses its link (its bridge port goes down) for longer than
  # the status topic's liveliness lease (3 s): the merger must notice, and
  # the fleet must end as without the outage once the link is back.
  wait_for_log merger.log "agent agent02 is alive" 30
  wait_for_log watch.log "agent02 running" 30  # else watch could end without it
  in_ns "$lan" ip link set port3 down
  down=$SECONDS
  echo "lan_test: agent02's link down at $(date +%T.%N | cut -c1-12) for $outage s"
  wait_for_log merger.log "agent agent02 is gone" "$outage"
  echo "lan_test: the merger noticed after $((SECONDS - down)) s"
  left=$((outage - (SECONDS - down)))
  [ "$left" -gt 0 ] && sleep "$left"
  in_ns "$lan" ip link set port3 up
  up=$SECONDS
  echo "lan_test: agent02's link up at $(date +%T.%N | cut -c1-12)"
fi

status=0
wait "${pids[4]}" || status=$?
pids[4]=
[ "$status" = 0 ] || fail "fleetmap watch on the fifth host did not see the fleet finish ($status)"
if [ "$outage" != 0 ]; then
  [ "$(grep -c "agent agent02 is alive" "$tmp/merger.log")" -ge 2 ] ||
    fail "the merger did not hear of agent02 again after the outage"
  grep -A1000 "agent02 silent" "$tmp/watch.log" | grep -q "agent02 running\|agent02 finished" ||
    fail "watch did not show agent02 silent, then back (link down at watch's $(
      watch_seconds "$down") s, up at $(watch_seconds "$up") s; watch's lines on agent02's state,
      of $(wc -l < "$tmp/watch.log"): $(grep -E "agent02 (running|silent|finished)" "$tmp/watch.log" |
      tr '\n' ';'))"
  echo "lan_test: the fleet settled $((SECONDS - up)) s after agent02's link came back"
fi
for n in 1 2 3; do
  status=0
  wait "${pids[$n]}" || status=$?
  pid=${pids[$n]}
  pids[$n]=  # reaped: cleanup must not signal the number again
  [ "$status" = 0 ] || fail "agent pid $pid exited with $status"
done
merger_pid=${pids[0]}
kill -TERM "$merger_pid"
status=0
wait "$merger_pid" || status=$?
pids[0]=
[ "$status" = 0 ] || fail "the merger exited with $status on SIGTERM"
grep -q "CYCLONEDDS_URI=$uri" "$tmp/merger.log" ||
  fail "the merger did not name the LAN configuration: $(grep -m1 CYCLONEDDS "$tmp/merger.log")"

python3 - "$tmp/watched" "$tmp/watch.log" <<'PY'
import json, sys
out, log = sys.argv[1], open(sys.argv[2]).read()
def check(ok, what):
    if not ok:
        sys.exit(f"lan_test: {what}\n{log[-3000:]}")
for agent in ("agent01", "agent02", "walker1"):
    check(f"{agent} finished" in log, f"watch did not see {agent} finish")
reports = json.load(open(f"{out}/reports.json"))
check(sorted(r["agent"] for r in reports) == ["agent01", "agent02"],
      f"reports.json holds {[r['agent'] for r in reports]}")
merged = json.load(open(f"{out}/merged_summary.json"))
check(merged["anchor"] == "agent01" and not merged["provisional"],
      f"merged map: anchor {merged['anchor']}, provisional {merged['provisional']}")
placed = sorted(r["agent"] for r in reports if r["verdict"] in ("anchor", "merged"))
check(placed == ["agent01", "agent02"], f"the reports place {placed}: {reports}")
check(sorted(a["agent"] for a in merged["agents"]) == placed,
      f"merged map agents {merged['agents']}, reports place {placed}")
check(merged["transmitters"] > 0, "the merged map has no transmitters")
check("merged occupancy revision" in log and "(walker1@" in log, "no merged occupancy of walker1")
check(open(f"{out}/merged_occupancy.bt", "rb").read(28) == b"# Octomap OcTree binary file",
      "merged_occupancy.bt is not an OctoMap file")
print(f"lan_test: watch on host 5 got {len(reports)} reports, merged map revision "
      f"{merged['revision']} ({merged['transmitters']} transmitters, agents {placed}) "
      "and walker1's merged occupancy")
PY
# The traffic went over the bridge: every host's port carried packets both ways.
i=0
for host in "${hosts[@]}"; do
  i=$((i + 1))
  stats=$(in_ns "$lan" cat "/sys/class/net/port$i/statistics/rx_packets" \
    "/sys/class/net/port$i/statistics/tx_packets" | tr '\n' ' ')
  read -r rx tx <<< "$stats"
  [ "$rx" -gt 0 ] && [ "$tx" -gt 0 ] || fail "$host's port carried rx $rx tx $tx packets"
done
echo "lan_test: a merger, three agents and watch on five network namespaces bridged in $lan"
