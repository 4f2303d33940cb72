#!/usr/bin/env bash
# The installed tree (docs/install.md): `cmake --install BUILD --prefix P`
# into a temporary prefix, then the installed binaries, run from a directory
# outside the source and build trees, must find everything in P: their
# version and configuration directory, the default scenario and configs of
# `fleetmap fleet`, the agent and merger binaries beside it, and the loopback
# DDS configuration; a short fleet (two agents, DDS domain DOMAIN, its own
# partition) must run to the end. With `deb`, the tree is the Debian
# package's instead (cpack -G DEB, unpacked with dpkg-deb -x; its prefix is
# /usr), whose dependencies must name the shared libraries it links.
#   tests/scripts/install_test.sh BUILD_DIR cmake|deb DOMAIN
set -euo pipefail
build=$(cd "$1" && pwd)
how=$2
domain=$3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "install_test: $*" >&2; exit 1; }

case $how in
  cmake)
    prefix=$tmp/prefix
    cmake --install "$build" --prefix "$prefix" > "$tmp/install.log"
    ;;
  deb)
    cpack --config "$build/CPackConfig.cmake" -G DEB -B "$tmp/deb" > "$tmp/cpack.log" ||
      fail "cpack failed: $(tail -5 "$tmp/cpack.log")"
    deb=$(ls "$tmp"/deb/fleetmap_*.deb)
    depends=$(dpkg-deb -f "$deb" Depends)
    for lib in libddsc0 libprotobuf libcairo2 libspdlog; do
      case $depends in *"$lib"*) ;; *) fail "$deb does not depend on $lib: $depends" ;; esac
    done
    dpkg-deb -x "$deb" "$tmp/root"
    prefix=$tmp/root/usr
    ;;
  *) fail "unknown mode $how (cmake or deb)" ;;
esac
config=$prefix/share/fleetmap/config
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
env -u CYCLONEDDS_URI timeout 300 "$prefix/bin/fleetmap" fleet --agents 2 --rate 0 --domain "$domain" \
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
