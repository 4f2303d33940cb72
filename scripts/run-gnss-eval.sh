#!/usr/bin/env bash
# Regenerates the GNSS mapper's accuracy on the simulated city block
# (config/gnss/city_block.txtpb) in docs/evaluation/gnss/: the paper's
# settings (prior 0.5, R_th 1e-3, at most 60 iterations), the same without
# the early stop, and with a prior of 0.3. A few seconds each.
#   scripts/run-gnss-eval.sh
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh build >/dev/null
scene=config/gnss/city_block.txtpb
build/tools/fleetmap gnss eval "$scene" -o docs/evaluation/gnss/paper-settings
build/tools/fleetmap gnss eval "$scene" --residual-threshold 0 -o docs/evaluation/gnss/no-early-stop
build/tools/fleetmap gnss eval "$scene" --residual-threshold 0 --prior 0.3 \
  -o docs/evaluation/gnss/prior-0.3
# A diagnostic: the same scene with exact fixes (HDOP 0.01), to tell the
# model's limit from the position errors' (docs/gnss.md).
exact=$(mktemp --suffix=.txtpb)
trap 'rm -f "$exact"' EXIT
sed 's/fix { hdop: 1.0 uere_m: 5.0 }/fix { hdop: 0.01 uere_m: 5.0 }/' "$scene" > "$exact"
build/tools/fleetmap gnss eval "$exact" --residual-threshold 0 --particles 5 \
  -o docs/evaluation/gnss/exact-fixes
sed -i "s|$exact|$scene (with HDOP 0.01 by scripts/run-gnss-eval.sh)|g" \
  docs/evaluation/gnss/exact-fixes/accuracy.md

# The crowd and the channel (docs/gnss.md, "A crowd, and a channel measured
# on a real drive"): the SNR spread of the real F9K drive against the two
# scenes' channels, the crowd scene mapped, and the table of both channels
# with 3, 12 and 36 walkers (about five minutes).
crowd=config/gnss/city_crowd.txtpb
f9k=../shared/gnss-data/gps-measurement-tools/MTV.Local1.ublox-F9K.20200206-181434.nmea
{
  echo "Made by \`scripts/run-gnss-eval.sh\` (\`fleetmap gnss snr-stats\`), $(date -u +%Y-%m-%d)."
  echo
  for source in "$f9k" "--scene $scene" "--scene $crowd"; do
    echo '```'
    # shellcheck disable=SC2086  # "--scene FILE" splits into its two words
    build/tools/fleetmap gnss snr-stats $source 2>/dev/null
    echo '```'
    echo
  done
} > docs/evaluation/gnss/snr-stats.md.tmp
mv docs/evaluation/gnss/snr-stats.md.tmp docs/evaluation/gnss/snr-stats.md
build/tools/fleetmap gnss eval "$crowd" -o docs/evaluation/gnss/city-crowd
variants=$(mktemp -d)
trap 'rm -f "$exact"; rm -rf "$variants"' EXIT
paper_channel='s/rician_k: 10.0 nlos_offset_db: 18.0 nlos_sigma_db: 5.0/rician_k: 2.0 nlos_offset_db: 18.0 nlos_sigma_db: 10.0/'
keep12='id: "walker[0-9]+_([4-9]|1[01])"'  # walkers _0 .. _3 of each walk
keep3='id: "walker[0-9]+_([1-9]|1[01])"'   # walker _0: the city block's walks
grep -v -E "$keep3" "$crowd" > "$variants/drive-3.txtpb"
grep -v -E "$keep12" "$crowd" > "$variants/drive-12.txtpb"
for n in 3 12; do
  sed "$paper_channel" "$variants/drive-$n.txtpb" > "$variants/paper-$n.txtpb"
done
sed "$paper_channel" "$crowd" > "$variants/paper-36.txtpb"
# The crowd with other seeds of the simulator (fixes, SNR): how much the
# rows move by chance alone.
for seed in 8 9; do
  sed "s/^seed: 7$/seed: $seed/" "$crowd" > "$variants/drive-36-seed$seed.txtpb"
done
for v in paper-3 paper-12 paper-36 drive-3 drive-12 drive-36-seed8 drive-36-seed9; do
  build/tools/fleetmap gnss eval "$variants/$v.txtpb" -o "$variants/$v" > /dev/null
done
{
  echo "Loopy BP SLAM (K = 30, prior 0.5, the paper's R_th and at most 60 iterations),"
  echo "and the same followed by one turn of shadow matching and SLAM again (patent"
  echo "method 2200), on the city block's buildings and satellites with 3, 12 or 36"
  echo "walkers, and the SNR"
  echo "drawn with the paper's channel (Rician K 2, NLOS sigma 10 dB) or the channel"
  echo "measured on the real F9K drive (K 10, sigma 5 dB); the mapper's model is the"
  echo "paper's in every row; the scene's seed is 7 but where a row says otherwise."
  echo "Made by \`scripts/run-gnss-eval.sh\` from"
  echo "\`$crowd\` (walkers and channel edited by the script), $(date -u +%Y-%m-%d)."
  echo
  scripts/gnss_crowd_table.py \
    "paper's channel, 3 walkers=$variants/paper-3" \
    "paper's channel, 12 walkers=$variants/paper-12" \
    "paper's channel, 36 walkers=$variants/paper-36" \
    "drive's channel, 3 walkers=$variants/drive-3" \
    "drive's channel, 12 walkers=$variants/drive-12" \
    "drive's channel, 36 walkers (city_crowd.txtpb)=docs/evaluation/gnss/city-crowd" \
    "drive's channel, 36 walkers, seed 8=$variants/drive-36-seed8" \
    "drive's channel, 36 walkers, seed 9=$variants/drive-36-seed9"
} > docs/evaluation/gnss/crowd-sweep.md.tmp
mv docs/evaluation/gnss/crowd-sweep.md.tmp docs/evaluation/gnss/crowd-sweep.md
# Method 2200 with the smoother instead of the filter (--smoother), on the
# crowd with seeds 7, 8 and 9, beside the filter's rows of the runs above.
build/tools/fleetmap gnss eval "$crowd" --smoother -o docs/evaluation/gnss/city-crowd-smoother
for seed in 8 9; do
  build/tools/fleetmap gnss eval "$variants/drive-36-seed$seed.txtpb" --smoother \
    -o "$variants/smoother-seed$seed" > /dev/null
done
{
  echo "Patent method 2200 (one turn) with shadow matching's positions filtered (the"
  echo "default) or smoothed (\`--smoother\`: a Rauch-Tung-Striebel pass over the"
  echo "particle filter's moments, docs/gnss.md), on \`$crowd\` with the simulator's"
  echo "seeds 7, 8 and 9. Made by \`scripts/run-gnss-eval.sh\`, $(date -u +%Y-%m-%d)."
  echo
  scripts/gnss_crowd_table.py \
    "seed 7=docs/evaluation/gnss/city-crowd" "seed 7=docs/evaluation/gnss/city-crowd-smoother" \
    "seed 8=$variants/drive-36-seed8" "seed 8=$variants/smoother-seed8" \
    "seed 9=$variants/drive-36-seed9" "seed 9=$variants/smoother-seed9"
} > docs/evaluation/gnss/smoother.md.tmp
mv docs/evaluation/gnss/smoother.md.tmp docs/evaluation/gnss/smoother.md
