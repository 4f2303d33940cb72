#!/usr/bin/env bash
# The GNSS mapper on the real u-blox F9K drive of ../shared/gnss-data/
# gps-measurement-tools (Mountain View, 2020-02-07; RTK fixes for most
# epochs), its positions against the NovAtel SPAN reference of the same
# drive, reported as they are: with the default C_t (HDOP x 5 m) and with
# a UERE of 0.5 m that suits RTK fixes better. Writes
# docs/evaluation/gnss/f9k-uere*/ (summary.md, positions.csv, map.bt,
# slices.png). About 20 s.
#   scripts/run-gnss-f9k.sh [DATA_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
data=${1:-../shared/gnss-data/gps-measurement-tools}
scripts/build.sh build >/dev/null
for uere in 5 0.5; do
  build/tools/fleetmap gnss map "$data/MTV.Local1.ublox-F9K.20200206-181434.nmea" \
    --reference "$data/MTV.Local1.SPAN.20200206-181434.gga" --uere "$uere" \
    -o "docs/evaluation/gnss/f9k-uere$uere"
done
