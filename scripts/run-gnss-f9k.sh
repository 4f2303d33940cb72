#!/usr/bin/env bash
# The GNSS mapper on the real u-blox F9K drive of ../shared/gnss-data/
# gps-measurement-tools (Mountain View, 2020-02-07; RTK fixes for most
# epochs), its positions against the NovAtel SPAN reference of the same
# drive, reported as they are: with the default C_t (HDOP x a UERE by fix
# quality: 0.05 m RTK fixed, 0.5 m RTK float, 1 m DGPS, 5 m otherwise) and
# with one UERE of 5 m for every fix. Writes docs/evaluation/gnss/f9k-*/
# (summary.md, positions.csv, map.bt, slices.png). About 30 s.
#   scripts/run-gnss-f9k.sh [DATA_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
data=${1:-../shared/gnss-data/gps-measurement-tools}
scripts/build.sh build >/dev/null
log="$data/MTV.Local1.ublox-F9K.20200206-181434.nmea"
reference="$data/MTV.Local1.SPAN.20200206-181434.gga"
rm -rf docs/evaluation/gnss/f9k-uere0.5 docs/evaluation/gnss/f9k-uere5
build/tools/fleetmap gnss map "$log" --reference "$reference" -o docs/evaluation/gnss/f9k-by-quality
build/tools/fleetmap gnss map "$log" --reference "$reference" --uere-all 5 \
  -o docs/evaluation/gnss/f9k-uere5-all
