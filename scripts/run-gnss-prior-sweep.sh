#!/usr/bin/env bash
# Regenerates docs/evaluation/gnss/height-prior.md and
# docs/evaluation/gnss/city-crowd-height-prior/ (docs/gnss.md, "A prior that
# falls with height"): loopy BP SLAM and patent method 2200 on the crowd
# (config/gnss/city_crowd.txtpb, simulator seeds 7 to 11) with the
# paper's flat prior 0.5, with a prior falling from 0.5 in the ground layer
# to --prior-top in the top layer, and with neighbouring cells coupled
# (--coupling). The value 0.48 was chosen on seed 7; seeds 8 to 11 check it.
# 18 runs of `fleetmap gnss eval`, about 2 minutes each on 2 cores.
#   scripts/run-gnss-prior-sweep.sh
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh build >/dev/null
crowd=config/gnss/city_crowd.txtpb
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for seed in 8 9 10 11; do
  sed "s/^seed: 7$/seed: $seed/" "$crowd" > "$work/seed$seed.txtpb"
done
scene_of() { if [ "$1" = 7 ]; then echo "$crowd"; else echo "$work/seed$1.txtpb"; fi; }

# name, seed, flags
runs=(
  "flat 7" "flat 8" "flat 9" "flat 10" "flat 11"
  "top0.48 7 --prior-top 0.48" "top0.48 8 --prior-top 0.48" "top0.48 9 --prior-top 0.48"
  "top0.48 10 --prior-top 0.48" "top0.48 11 --prior-top 0.48"
  "top0.46 7 --prior-top 0.46" "top0.46 8 --prior-top 0.46" "top0.46 9 --prior-top 0.46"
  "top0.4 7 --prior-top 0.4" "top0.3 7 --prior-top 0.3"
  "J0.3 7 --coupling 0.3" "J1 7 --coupling 1"
  "top0.48-J0.3 7 --prior-top 0.48 --coupling 0.3"
)
i=0
for r in "${runs[@]}"; do
  i=$((i + 1))
  read -r name seed flags <<< "$r"
  echo "[$i/${#runs[@]}] seed $seed ${flags:-(flat prior 0.5)}" >&2
  # shellcheck disable=SC2086  # the flags split into their words
  build/tools/fleetmap gnss eval "$(scene_of "$seed")" $flags -o "$work/$name-$seed" 2>/dev/null \
    > /dev/null
done

out=docs/evaluation/gnss
rm -rf "$out/city-crowd-height-prior"
mkdir -p "$out/city-crowd-height-prior"
cp "$work/top0.48-7/"{accuracy.md,accuracy.csv,positions.csv,map.png} \
  "$out/city-crowd-height-prior/"
{
  echo "Loopy BP SLAM (K = 30, the paper's R_th, at most 60 iterations) and patent method"
  echo "2200 (one turn of shadow matching and SLAM again) on \`$crowd\` with the"
  echo "simulator's seeds 7 to 11, under the paper's flat prior 0.5 and two priors"
  echo "beyond the paper: one falling linearly by layer from 0.5 in the ground layer to"
  echo "\`--prior-top\` in the top layer (25–30 m), and a factor exp(J [m_i = m_j]) per"
  echo "pair of face neighbours (\`--coupling J\`). Made by"
  echo "\`scripts/run-gnss-prior-sweep.sh\`, $(date -u +%Y-%m-%d)."
  echo
  scripts/gnss_crowd_table.py \
    "seed 7, flat 0.5=$work/flat-7" "seed 8, flat 0.5=$work/flat-8" \
    "seed 9, flat 0.5=$work/flat-9" "seed 10, flat 0.5=$work/flat-10" \
    "seed 11, flat 0.5=$work/flat-11" \
    "seed 7, top 0.48=$work/top0.48-7" "seed 8, top 0.48=$work/top0.48-8" \
    "seed 9, top 0.48=$work/top0.48-9" "seed 10, top 0.48=$work/top0.48-10" \
    "seed 11, top 0.48=$work/top0.48-11" \
    "seed 7, top 0.46=$work/top0.46-7" "seed 8, top 0.46=$work/top0.46-8" \
    "seed 9, top 0.46=$work/top0.46-9" \
    "seed 7, top 0.4=$work/top0.4-7" "seed 7, top 0.3=$work/top0.3-7" \
    "seed 7, J 0.3=$work/J0.3-7" "seed 7, J 1=$work/J1-7" \
    "seed 7, top 0.48 and J 0.3=$work/top0.48-J0.3-7"
} > "$out/height-prior.md.tmp"
mv "$out/height-prior.md.tmp" "$out/height-prior.md"
echo "wrote $out/height-prior.md and $out/city-crowd-height-prior/" >&2
