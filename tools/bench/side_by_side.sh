#!/usr/bin/env bash
# The README's side-by-side figures (Performance > Side by side with the official PyTorch), one run after
# another: run it on an otherwise idle machine (a build beside it makes the figures meaningless). Never in
# tests or CI. Needs the official runner (REFERENCE, e.g. ../shared/reference) and Debian's python3-torch.
#   tools/bench/side_by_side.sh W.safetensors W-int8.safetensors REFERENCE [OUT]
# W: fp32 VGGT-1B-shaped weights (build/tools/make_random_checkpoint --out W --heads camera,depth,point),
# W-int8: `build/vggt-edge quantize --weights W --out W-int8 --scheme int8`. OUT (default side_by_side/)
# receives every JSON and log.txt with each command's wall time.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
W="$1" W8="$2" REF="$3" OUT="${4:-side_by_side}"
exe="$root/build/vggt-edge"
mkdir -p "$OUT"; log="$OUT/log.txt"; : >"$log"
t() { local s e; s=$(date +%s.%N); "$@"; e=$(date +%s.%N); echo "WALL $(echo "$e - $s" | bc) :: $*" >>"$log"; }
echo "== $(date -u) $(nproc) cores; load $(cut -d' ' -f1-3 /proc/loadavg)" >>"$log"
# Selection embedding: 17 frames at 224 px, ours (fp32, int8) and the official DINOv2-L.
t "$exe" bench embed --weights "$W" --res 224 --frames 17 --reference "$REF" --json >"$OUT/embed_f32.json" 2>>"$log"
t "$exe" bench embed --weights "$W8" --res 224 --frames 17 --json >"$OUT/embed_int8.json" 2>>"$log"
# Whole model, 518x392, camera + depth + point.
for S in 1 2; do
  t /usr/bin/python3 "$REF/run_official.py" --weights "$W" --frames $S --size 518x392 --threads "$(nproc)" --repeat 1 \
    --out "$OUT/official_$S.safetensors" --json >"$OUT/official_$S.json" 2>>"$log"
  t "$exe" bench model --weights "$W" --frames $S --size 518x392 --json >"$OUT/ours_f32_$S.json" 2>>"$log"
  t "$exe" bench model --weights "$W8" --frames $S --size 518x392 --json >"$OUT/ours_int8_$S.json" 2>>"$log"
done
# First run: an empty Mesa shader cache, then the same command again.
seq="$root/data/demo/tum_fr3_office_sg17"
for cfg in "224 3" "518 2"; do
  set -- $cfg
  rm -rf "$OUT/mesa_cache_$1" "$OUT/cold_$1" "$OUT/warm_$1"; mkdir -p "$OUT/mesa_cache_$1"
  for run in cold warm; do
    MESA_SHADER_CACHE_DIR="$OUT/mesa_cache_$1" t "$exe" reconstruct "$seq" --weights "$W8" --frames "$2" --target-size "$1" \
      --embedding weightfree --out "$OUT/${run}_$1" -q 2>>"$log"
  done
done
echo "== done $(date -u)" >>"$log"
cat "$log"
