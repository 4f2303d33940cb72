#!/usr/bin/env bash
# Installs every Debian package that fleetmap's build, tests and benchmarks
# need. Non-interactive and idempotent; run as root (or through sudo).
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git python3
  clang-format
  # DDS: Cyclone DDS C API and its IDL compiler (idlc).
  cyclonedds-dev cyclonedds-tools
  # Algorithms (GeographicLib: geodetic <-> local ENU for the GNSS mapper).
  libeigen3-dev libcgal-dev libgmp-dev libmpfr-dev libboost-dev libgeographiclib-dev
  # Files and wire schemas.
  libprotobuf-dev protobuf-compiler zlib1g-dev
  # Flat hash maps for the visibility maps.
  libabsl-dev
  # Pictures.
  libcairo2-dev
  # Command line, logging, JSON output.
  libcli11-dev libspdlog-dev libfmt-dev nlohmann-json3-dev
  # Tests and benchmarks (OctoMap: the ray tracing baseline).
  libgtest-dev libgmock-dev libbenchmark-dev liboctomap-dev
  # The LAN test's emulated hosts (ip netns, veth, bridge; tests/scripts/lan_test.sh).
  iproute2
)

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages already installed"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
