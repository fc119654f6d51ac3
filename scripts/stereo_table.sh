#!/usr/bin/env bash
# The accuracy table of BENCHMARKS.md's "Sparse non-pixel stereo": every matcher on the shared pairs
# through `sleipnir stereo --json`, one thread; for the sparse matcher also SGBM and StereoBM on the
# very pixels it returned (like with like). Prints Markdown rows.
#   scripts/stereo_table.sh [build/bin/sleipnir] [../shared/data/stereo]
set -euo pipefail
bin=${1:-build/bin/sleipnir}
data=${2:-../shared/data/stereo}
# pair, ground-truth scale, disparities (stereo/REFERENCE.md's ranges)
pairs=("tsukuba 16 16" "venus 8 32" "teddy 4 64" "kitti2015_000000 256 128" "aloe 1 256")
echo "| pair | method | points | ms | scored | bad>1 | bad>2 | SGBM on its pixels: scored, its bad>1, SGBM bad>1 | BM on its pixels: its bad>1, BM bad>1 |"
echo "|---|---|---|---|---|---|---|---|---|"
for entry in "${pairs[@]}"; do
  read -r name scale nd <<<"$entry"
  dir=$data/$name
  mask=()
  [[ -f $dir/nonocc.png ]] && mask=(--mask "$dir/nonocc.png")
  ext=png
  [[ -f $dir/left.jpg ]] && ext=jpg  # Aloe is the JPEG pair OpenCV's samples ship
  for run in "dense" "sparse accurate" "sparse paper" "bm" "sgbm"; do
    read -r method preset <<<"$run"
    extra=()
    [[ -n ${preset:-} ]] && extra=(--preset "$preset")
    "$bin" stereo --left "$dir/left.$ext" --right "$dir/right.$ext" --gt "$dir/disp_gt.png" --gt-scale "$scale" \
      "${mask[@]}" --max-disparity "$nd" --method "$method" "${extra[@]}" --threads 1 --repeat 3 --json |
      /usr/bin/python3 -c '
import json, sys
j = json.load(sys.stdin)
name, run = sys.argv[1], sys.argv[2]
pct = lambda v: "%.2f%%" % (100 * v)
same = lambda p: "%d, %s, %s" % (j[p + "_scored_same_pixels"], pct(j["bad1_same_pixels_as_" + p]), pct(j[p + "_bad1_same_pixels"])) if p + "_scored_same_pixels" in j else ""
same_bm = "%s, %s" % (pct(j["bad1_same_pixels_as_bm"]), pct(j["bm_bad1_same_pixels"])) if "bm_scored_same_pixels" in j else ""
print("| %s | %s | %d | %.1f | %d | %s | %s | %s | %s |" % (name, run, j["points"], j["ms"], j["scored"], pct(j["bad1"]), pct(j["bad2"]), same("sgbm"), same_bm))
' "$name" "$run"
  done
done
