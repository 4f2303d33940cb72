#!/usr/bin/env bash
# Builds fleetmap and runs the matching example of thesis
# Fig. 3.6 (examples/fig3_6): first the classical standard method alone, which
# merges with a wrong rotation, then with the visibility check stage, which
# finds the true match, writes the combined map and draws the match
# (out/fig3_6_match.png: user, prior and combined map, hexagons coloured by
# the visibility of transmitter C).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh build >/dev/null
cli=build/tools/fleetmap
ex=examples/fig3_6
mkdir -p out
echo "== standard method, NT = 3, without the check stage"
"$cli" match "$ex/user.txtpb" "$ex/prior.txtpb" --method standard --nt 3 --no-check
echo
echo "== standard method, NT = 3, with the visibility check stage"
"$cli" match "$ex/user.txtpb" "$ex/prior.txtpb" --method standard --nt 3 -o out/fig3_6_combined.fmap
echo
"$cli" inspect out/fig3_6_combined.fmap
echo
"$cli" render match "$ex/user.txtpb" "$ex/prior.txtpb" --method standard --nt 3 --transmitter 2 \
  -o out/fig3_6_match.png
