#!/usr/bin/env bash
# gpu-check.sh: what a GPU machine lent for a few minutes must tell us, in one run of the bundle
# (tools/bundle/make_bundle.sh) on a machine with nothing of ours and no Vulkan loader installed.
#
#   gpu-check.sh [--quick] [--budget SECONDS] [--work DIR] [--overwrite] [OUT_DIR]
#
# OUT_DIR (default $OUT, else ./gpu-check-out) receives everything: one log per step
# (<step>.log), the JSON each command prints (info.json, selfcheck.json, test_*.json,
# bench_*.json, profile.json, profile_trace.json), system.txt (machine, load, nvidia-smi),
# icd.txt (the Vulkan driver used and why), summary.txt (one line per step and the verdict) and
# summary.json. Results are written as they come, not staged: a run cut off by a timeout still
# leaves every finished step's files.
#
# Steps (each with its own time limit; a failing step does not stop the others; a step that would
# start with less than 10 s of the budget left is NOTRUN, which the verdict counts as a failure):
#   environment   the libraries resolve (ldd), the machine, nvidia-smi if present, the driver chosen
#   info          vggt-edge info --json                        selfcheck  vggt-edge selfcheck --json
#   test_ops, test_ops_coopmat (where the device has cooperative matrices: none may skip),
#   test_ops_attention_tiles, test_model_forward    the tests, Khronos validation layer on
#   bench_gemm_{fp32,fp16,int8,coopmat,fp16_tiled}   Y = X·Wᵀ + b at a VGGT-1B MLP shape
#                 (S = 8 frames of 518×392: 8328 tokens, 1024 → 4096), vs OpenBLAS
#   bench_attention_{global,frame}   S = 8 global attention (8328 tokens) and frame attention
#   checkpoint    make_random_checkpoint: random VGGT-1B weights, fp32 (made while the tests run)
#   bench_model_s{1,2,8}   the whole model at 518×392 with those weights
#   profile       per-dispatch GPU timestamps of the model at S = 2, a Chrome trace
# --quick (lavapipe, CI): small shapes, the tiny fixture model instead of VGGT-1B, no 1B weights,
# test_ops without its beyond-one-binding tests and test_model_forward without its full-width and
# 1B-memory tests; default budget 780 s (lavapipe compiles every kernel with LLVM on first use).
# Default budget: 480 s (the lent machine's command limit is 600 s). Exit 0 when every step that
# ran passed, 1 otherwise, 2 for a usage error.
set -uo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
quick=0
budget=""
work=""
overwrite=0
out_dir=""
usage() { sed -n '4p' "${BASH_SOURCE[0]}" | sed 's/^# *//' >&2; exit 2; }
while (($#)); do
  case "$1" in
    --quick) quick=1 ;;
    --budget) [[ "${2:-}" =~ ^[0-9]+$ ]] || usage; budget="$2"; shift ;;
    --work) [[ -n "${2:-}" ]] || usage; work="$2"; shift ;;
    --overwrite) overwrite=1 ;;
    -h|--help) sed -n '2,32p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "gpu-check.sh: unknown option $1" >&2; usage ;;
    *) [[ -z "$out_dir" ]] || usage; out_dir="$1" ;;
  esac
  shift
done
out_dir="${out_dir:-${OUT:-$PWD/gpu-check-out}}"
budget="${budget:-$((quick ? 780 : 480))}"
if [[ -e "$out_dir/summary.txt" && $overwrite -eq 0 ]]; then
  echo "gpu-check.sh: $out_dir holds an earlier gpu-check (summary.txt): give --overwrite or another folder" >&2
  exit 2
fi
mkdir -p "$out_dir" || exit 2
out_dir="$(cd "$out_dir" && pwd)"
if [[ -e "$out_dir/summary.txt" ]]; then  # --overwrite: an earlier check's files only
  rm -rf "$out_dir"/*.log "$out_dir"/*.json "$out_dir"/{steps.tsv,summary.txt,system.txt,icd.txt,ldd.txt,icd}
fi
work="${work:-$(mktemp -d "${TMPDIR:-/tmp}/vge-gpu-check.XXXXXX")}"
mkdir -p "$work"
start=$SECONDS

say() { printf '[gpu-check] %s\n' "$*" | tee -a "$out_dir/summary.txt" >&2; }

# step NAME LIMIT_S [--json FILE] PROGRAM ARGS...: runs PROGRAM under the smaller of LIMIT_S and
# what is left of the budget, its output in NAME.log (with --json: stdout, the program's --json
# document, into FILE and stderr into the log); records status, exit code and seconds.
failed=()
passed=0
skipped=0
record() {  # NAME STATUS RC SECONDS NOTE
  printf '%s\t%s\t%s\t%s\t%s\n' "$1" "$2" "$3" "$4" "$5" >>"$out_dir/steps.tsv"
  say "$(printf '%-26s %-6s rc=%-3s %6ss  %s' "$1" "$2" "$3" "$4" "$5")"
  case "$2" in
    PASS) passed=$((passed + 1)) ;;
    SKIP) skipped=$((skipped + 1)) ;;
    *) failed+=("$1") ;;  # FAIL, NOTRUN
  esac
}
skip() { record "$1" SKIP - 0 "$2"; }
step() {
  local name="$1" limit="$2" stdout="$out_dir/$1.log"
  shift 2
  if [[ "${1:-}" == --json ]]; then stdout="$2"; shift 2; fi
  local left=$((budget - (SECONDS - start)))
  # Not run for want of time is not a pass: the verdict counts it as a failure.
  if ((left < 10)); then record "$name" NOTRUN - 0 "budget of ${budget} s spent"; return 1; fi
  ((limit > left)) && limit=$left
  local t0 rc note=""
  t0=$(date +%s.%N)
  timeout --kill-after=10 "$limit" "$@" >"$stdout" 2>>"$out_dir/$name.log"
  rc=$?
  local secs
  secs=$(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }')
  if ((rc == 124 || rc == 137)); then note="timed out after ${limit} s"; fi
  [[ -z "$note" && $rc -ne 0 ]] && note="$(grep -m 1 -iE 'error|fail|not found' "$out_dir/$name.log" | cut -c 1-160)"
  if ((rc == 0)); then
    note="$(step_note "$name")"
    record "$name" PASS "$rc" "$secs" "$note"
  else
    record "$name" FAIL "$rc" "$secs" "$note (see $name.log)"
  fi
  return $rc
}
# The first value of "KEY" in a JSON file (numbers as written, strings without quotes).
jfield() { grep -o -m 1 "\"$2\""': *\("[^"]*"\|[-0-9.e+]*\|true\|false\|null\)' "$1" 2>/dev/null | head -n 1 | sed 's/^[^:]*: *//; s/"//g'; }
# A few figures per step for its summary line, from what the step wrote.
step_note() {
  local j="$out_dir/$1.json"
  case "$1" in
    test_*) grep -E '^\[  (PASSED|SKIPPED|FAILED) +\]' "$out_dir/$1.log" | tr -s ' \n' ' ' ;;
    info) echo "$(jfield "$out_dir/info.json" name), $(jfield "$out_dir/info.json" driver_info), coopmat $(jfield "$out_dir/info.json" cooperative_matrix)" ;;
    selfcheck) echo "$(grep -o '"ok": true' "$j" | wc -l) checks ok, $(grep -o '"ok": false' "$j" | wc -l) not" ;;
    # The CPU reference: OpenBLAS's figure, or "null" and why where the machine has no OpenBLAS.
    bench_gemm_*) echo "kernel $(jfield "$j" kernel), $(jfield "$j" gpu_gflops) GFLOP/s on the GPU, OpenBLAS $(jfield "$j" openblas_gflops || true) GFLOP/s ($(jfield "$j" reference | cut -c 1-60)), max rel err $(jfield "$j" max_rel_err)" ;;
    bench_attention_*) echo "$(jfield "$j" gflops) GFLOP/s, $(jfield "$j" gpu_ms) ms, CPU reference $(jfield "$j" reference_ms) ms ($(jfield "$j" reference_blas | cut -c 1-40)), max rel err $(jfield "$j" max_rel_err)" ;;
    bench_model_*) echo "$(jfield "$j" seconds) s, peak device $(jfield "$j" peak_device_bytes) B, weights streamed: $(jfield "$j" weights_streamed)" ;;
    profile) grep -m 1 -E '^ *roof' "$out_dir/profile.log" | cut -c 1-120 ;;
    *) ;;
  esac
  return 0
}

# --- environment ----------------------------------------------------------------------------
# shellcheck source=env.sh
source "$here/env.sh"
{
  echo "gpu-check $(date -u +%Y-%m-%dT%H:%M:%SZ)  mode: $([[ $quick == 1 ]] && echo quick || echo full)  budget: $budget s"
  cat "$here/MANIFEST.txt" 2>/dev/null | head -n 3
  echo "--- uname"; uname -a
  echo "--- os"; cat /etc/os-release 2>/dev/null | head -n 4
  echo "--- cpu"; grep -m 1 'model name' /proc/cpuinfo; echo "cores: $(nproc)"
  echo "--- memory"; free -m 2>/dev/null || head -n 3 /proc/meminfo
  echo "--- load at start"; uptime 2>/dev/null || cat /proc/loadavg
  if command -v nvidia-smi >/dev/null; then
    echo "--- nvidia-smi"; nvidia-smi 2>&1
    nvidia-smi --query-gpu=name,driver_version,memory.total,clocks.max.sm --format=csv 2>&1
  else
    echo "--- nvidia-smi: not on PATH"
  fi
} >"$out_dir/system.txt" 2>&1
VGE_ICD_DIR="$out_dir/icd"
if vge_find_icd; then icd_ok=1; else icd_ok=0; fi
{
  echo "driver: $VGE_ICD_NOTE"
  echo "VK_ICD_FILENAMES=${VK_ICD_FILENAMES:-}"
  echo "validation layer: ${VGE_LAYER_NOTE:-?}"
  echo "VK_LAYER_PATH=${VK_LAYER_PATH:-}"
  echo "GCC runtime: ${VGE_GCC_RUNTIME_NOTE:-?}"
  echo "LD_LIBRARY_PATH=${LD_LIBRARY_PATH:-}"
  for j in ${VK_ICD_FILENAMES//:/ }; do echo "--- $j"; cat "$j"; done
} >"$out_dir/icd.txt" 2>&1
say "Vulkan driver: $VGE_ICD_NOTE"
# The libraries resolve and a driver was found (no time limit: ldd and a file test).
layer_lib="$(sed -n 's|.*"library_path": *"\([^"]*\)".*|\1|p' "${VK_LAYER_PATH%%:*}/VkLayer_khronos_validation.json" 2>/dev/null)"
ldd "$here"/bin/* "$here"/lib/*.so.[0-9]* "$here"/lib/gcc-runtime/*.so* ${layer_lib:+"$layer_lib"} \
  >"$out_dir/ldd.txt" 2>&1
if grep -q "not found" "$out_dir/ldd.txt"; then
  record environment FAIL 1 0 "libraries not found: $(grep "not found" "$out_dir/ldd.txt" | sort -u | tr -s ' \t\n' ' ')"
elif ((icd_ok == 0)); then
  record environment FAIL 1 0 "$VGE_ICD_NOTE"
else
  record environment PASS 0 0 "$(nproc) cores, $(grep -m 1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')"
fi

vge="$here/bin/vggt-edge"
tiny="$here/share/vggt-edge/tests/data/golden/tiny-a"
step info 60 --json "$out_dir/info.json" "$vge" info --json
"$vge" --version >>"$out_dir/info.log" 2>&1
has_coopmat=0
grep -q '"cooperative_matrix": true' "$out_dir/info.json" 2>/dev/null && has_coopmat=1

# The 1B weights are made while the tests run (CPU and disk only); bench_model waits for them.
ckpt="$work/vggt1b-random-fp32.safetensors"
ckpt_pid=""
if ((quick == 0)); then
  ckpt_t0=$(date +%s.%N)
  timeout 240 "$here/bin/make_random_checkpoint" --out "$ckpt" --overwrite >"$out_dir/checkpoint.log" 2>&1 &
  ckpt_pid=$!
fi

VGGT_EDGE_VALIDATE=1 step selfcheck 120 --json "$out_dir/selfcheck.json" "$vge" selfcheck --json
tests="$here/bin"
# --quick leaves out the tests whose tensors exceed one binding (lavapipe's 128 MiB
# maxStorageBufferRange): minutes of lavapipe time, and a GPU's larger limits test other splits.
ops_filter='*'
((quick)) && ops_filter='-*Large*:*BeyondOneBinding*'
# Its time on lavapipe (2 cores, a cold Mesa shader cache, --quick): 277 s.
ops_limit=300
((quick)) && ops_limit=450
VGGT_EDGE_VALIDATE=1 step test_ops "$ops_limit" "$tests/test_ops" --gtest_brief=1 --gtest_filter="$ops_filter" \
  --gtest_output="json:$out_dir/test_ops.json"
if ((has_coopmat)); then
  # A cooperative-matrix test that finds no usable matrix shape fails instead of skipping.
  VGGT_EDGE_VALIDATE=1 VGGT_EDGE_REQUIRE_COOPMAT=1 step test_ops_coopmat 120 "$tests/test_ops" --gtest_brief=1 --gtest_filter='*CoopMat*' \
    --gtest_output="json:$out_dir/test_ops_coopmat.json"
else
  skip test_ops_coopmat "the device has no VK_KHR_cooperative_matrix"
fi
# The attention kernel's non-default tiles (as ctest's AttentionTiles.OddRowsAndLongKeyBlocks).
VGGT_EDGE_VALIDATE=1 VGGT_EDGE_ATTN_ROWS=3 VGGT_EDGE_ATTN_KEYS=8 step test_ops_attention_tiles 120 \
  "$tests/test_ops" --gtest_brief=1 --gtest_filter='Shapes/AttentionT.*' --gtest_output="json:$out_dir/test_ops_attention_tiles.json"
forward_filter='*'
((quick)) && forward_filter='-BlockRealWidth.*:MemoryOnly1B.*'
VGGT_EDGE_VALIDATE=1 step test_model_forward 300 "$tests/test_model_forward" --gtest_brief=1 --gtest_filter="$forward_filter" \
  --gtest_output="json:$out_dir/test_model_forward.json"

# --- benchmarks (no validation: it would be what is measured) ----------------------------------
{ echo "--- load before the benchmarks"; uptime 2>/dev/null || cat /proc/loadavg; } >>"$out_dir/system.txt"
if ((quick)); then
  gemm=(--m 333 --n 257 --k 129 --repeat 3); attn_global=(--tokens 301 --heads 2 --dim 64 --batches 1 --repeat 3)
  attn_frame=(--tokens 129 --heads 2 --dim 64 --batches 3 --repeat 3)
else
  gemm=(--m 8328 --n 4096 --k 1024); attn_global=(--tokens 8328 --heads 16 --dim 64 --batches 1)
  attn_frame=(--tokens 1041 --heads 16 --dim 64 --batches 8)
fi
step bench_gemm_fp32 90 --json "$out_dir/bench_gemm_fp32.json" "$vge" bench gemm "${gemm[@]}" --weights f32 --json
step bench_gemm_fp16 90 --json "$out_dir/bench_gemm_fp16.json" "$vge" bench gemm "${gemm[@]}" --weights f16 --activations f16 --json
step bench_gemm_int8 90 --json "$out_dir/bench_gemm_int8.json" "$vge" bench gemm "${gemm[@]}" --weights int8 --json
if ((has_coopmat)); then
  VGGT_EDGE_GEMM_KERNEL=coopmat step bench_gemm_coopmat 90 --json "$out_dir/bench_gemm_coopmat.json" \
    "$vge" bench gemm "${gemm[@]}" --weights f16 --activations f16 --json
  # The same fp16 GEMM without cooperative matrices: what they are worth on this device.
  VGGT_EDGE_GEMM_KERNEL=tiled step bench_gemm_fp16_tiled 90 --json "$out_dir/bench_gemm_fp16_tiled.json" \
    "$vge" bench gemm "${gemm[@]}" --weights f16 --activations f16 --json
else
  skip bench_gemm_coopmat "the device has no VK_KHR_cooperative_matrix"
fi
step bench_attention_global 90 --json "$out_dir/bench_attention_global.json" "$vge" bench attention "${attn_global[@]}" --json
step bench_attention_frame 90 --json "$out_dir/bench_attention_frame.json" "$vge" bench attention "${attn_frame[@]}" --json

# --- the whole model ------------------------------------------------------------------------
if ((quick)); then
  weights=(--weights "$tiny/weights.safetensors" --config "$tiny/config.json"); size=56x42; frames=(1 2)
  profile_frames=2
else
  weights=(--weights "$ckpt"); size=518x392; frames=(1 2 8); profile_frames=2
  # Waited for within the budget: a checkpoint still being written when it is spent is stopped.
  while kill -0 "$ckpt_pid" 2>/dev/null && ((SECONDS - start < budget - 10)); do sleep 1; done
  cut_off=0
  if kill -0 "$ckpt_pid" 2>/dev/null; then kill "$ckpt_pid"; cut_off=1; fi
  wait "$ckpt_pid"
  rc=$?
  ls -l "$ckpt" >>"$out_dir/checkpoint.log" 2>&1
  secs=$(awk -v a="$ckpt_t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }')
  if ((cut_off)); then
    record checkpoint NOTRUN "$rc" "$secs" "stopped: budget of ${budget} s spent"
    rm -f "$ckpt"
  elif ((rc == 0)); then
    record checkpoint PASS 0 "$secs" "random VGGT-1B fp32, $(du -h "$ckpt" | cut -f1) (made alongside the tests)"
  else
    record checkpoint FAIL "$rc" "$secs" "make_random_checkpoint failed (see checkpoint.log)"
  fi
fi
if ((quick)) || [[ -f "$ckpt" ]]; then
  for s in "${frames[@]}"; do
    step "bench_model_s$s" 150 --json "$out_dir/bench_model_s$s.json" "$vge" bench model "${weights[@]}" \
      --frames "$s" --size "$size" --json
  done
  step profile 150 "$vge" profile "${weights[@]}" --frames "$profile_frames" --size "$size" \
    --trace "$out_dir/profile_trace.json" --save "$out_dir/profile.json" --overwrite
else
  for s in "${frames[@]}"; do skip "bench_model_s$s" "no checkpoint"; done
  skip profile "no checkpoint"
fi
rm -rf "$work"

# --- verdict --------------------------------------------------------------------------------
total=$((SECONDS - start))
{
  printf '{\n  "mode": "%s",\n  "seconds": %d,\n  "driver": "%s",\n  "steps": [\n' \
    "$([[ $quick == 1 ]] && echo quick || echo full)" "$total" "${VGE_ICD_NOTE//\"/\'}"
  awk -F'\t' '{ gsub(/"/, "\x27", $5); printf "%s    {\"name\": \"%s\", \"status\": \"%s\", \"rc\": \"%s\", \"seconds\": %s, \"note\": \"%s\"}", (NR > 1 ? ",\n" : ""), $1, $2, $3, ($4 == "" ? 0 : $4), $5 }' \
    "$out_dir/steps.tsv"
  printf '\n  ],\n  "verdict": "%s"\n}\n' "$([[ ${#failed[@]} -eq 0 ]] && echo PASS || echo FAIL)"
} >"$out_dir/summary.json"
if ((${#failed[@]} == 0)); then
  say "verdict: PASS ($passed passed, $skipped skipped, ${total} s)"
  exit 0
fi
say "verdict: FAIL (${#failed[@]} failed: ${failed[*]}; $passed passed, $skipped skipped, ${total} s)"
exit 1
