#!/usr/bin/env bash
# The op tests and the tiny model under the device profiles of tests/data/device_profiles/
# (VGGT_EDGE_LIMITS, src/runtime/device_profile.h), each at one of lavapipe's real subgroup widths
# (LP_NATIVE_VECTOR_WIDTH=128|256|512: 4/8/16 lanes), so the limits, the missing features and the
# subgroup-size logic all run for real. A run passes when every test passes, or when every failure
# is a refusal up front ("kernel K needs F, which D under the profile P lacks", or an op naming
# the limit) matching what this file expects of that profile — never a wrong result, never an
# unexpected refusal. Each run prints how many tests passed and how many were refused.
#   tools/device_profiles.sh [BUILD_DIR]     (CI: .ci/run; ~N minutes here, see the README)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-${VGGT_EDGE_BUILD_DIR:-$root/build}}"
profiles="$root/tests/data/device_profiles"
logs="$(mktemp -d)"
trap 'rm -rf "$logs"' EXIT

# The op tests that read through the paths a profile changes (texel/storage reads, workgroup and
# shared-memory limits, subgroup widths, fp16/int8 features); the rest of test_ops does not look
# at the device's limits. Left to the op suite: StorageReads.* (it makes its own profiled context)
# and, for time, the *Large* tests (bindings past 128 MiB, the clamped maxStorageBufferRange of
# every profile here as of lavapipe; under the 65,536-texel profiles they would also take the
# storage reads at scale: not covered by this step).
# The tiny model: every op of the real forward pass, end to end. VGGT-1B recorded memory-only
# (MemoryOnly1B.*, seconds): every dispatch of 8 frames of 518² and 32 of 518×392 checked against
# the profile's binding limits and alignments (MoltenVK's 65,536 texels, 128 MiB and 256-byte offsets
# once stopped it at 8 frames: the fused QKV, a DPT head's full-resolution map, its 2-wide last conv).
ops_filter='*Gemm*:*Attention*:*Conv2d*:*Resize*:*KCenter*:*LayerNorm*:*Softmax*:*QkNormRope*:RowChunks.*-*Large*'
model_filter='TinyA.*:MemoryOnly1B.*'

# The refusals a profile may cause: a kernel whose SPIR-V needs a feature the profile took away
# (Context::kernel, runtime/spirv_requirements.h), attention's own check for subgroup shuffles,
# linear's for an fp16 output without 16-bit storage ...
feature='kernel [a-z0-9_]+ needs .+, which .+ lacks'
shuffle='attention: the device lacks subgroup shuffles'
f16y='F16 y needs storageBuffer16BitAccess, which .+ lacks'
storage16='kernel [a-z0-9_]+ needs .*16-bit storage.*, which .+ lacks'
# ... and linear's for a view whose first row is not on a minStorageBufferOffsetAlignment boundary
# (256 B at the spec minimum; a few GEMM tests bind such views).
align='linear: x, y and the residual must start on an offset the device can bind'

# profile file (without .json) | LP_NATIVE_VECTOR_WIDTH | the refusals expected (an extended regex
# every failure must match; empty: everything must pass). Widths: the profile's own where lavapipe
# has it (Mali and V3D: 16 lanes), else one of the others, so 4, 8 and 16 lanes all run.
runs=(
  "vulkan13_spec_minimum|128|$feature|$shuffle|$f16y|$align"
  "arm_mali_g710|512|$f16y|$storage16"
  "qualcomm_adreno_740|256|$f16y|$storage16"
  "raspberry_pi5_v3d71|512|$feature|$shuffle|$f16y"
  "nvidia_jetson_orin|256|$f16y|$storage16"
  "apple_m_moltenvk|128|$f16y|$storage16|$align"
  "testing/storage_reads|256|"
)

# Runs one binary under a profile; checks its failures against the expected refusals.
check() {
  local name="$1" width="$2" expect="$3" log="$4"
  shift 4
  local rc=0
  VGGT_EDGE_VALIDATE=1 VGGT_EDGE_LIMITS="$profiles/$name.json" LP_NATIVE_VECTOR_WIDTH="$width" "$@" --gtest_brief=1 \
    >"$log" 2>&1 || rc=$?
  local failures refusals
  failures=$(grep -c ': Failure$' "$log" || true)
  if [[ -z "$expect" ]]; then
    if [[ $rc -ne 0 ]]; then
      echo "[profiles] $name @ $width: $(basename "$1") FAILED (no refusal expected):" >&2
      tail -n 40 "$log" >&2
      return 1
    fi
    return 0
  fi
  refusals=$(grep -cE "C\+\+ exception with description \".*($expect)" "$log" || true)
  if [[ $failures -ne $refusals ]]; then
    echo "[profiles] $name @ $width: $(basename "$1"): $failures failures, only $refusals are the expected refusals ($expect):" >&2
    grep -B2 -A6 ': Failure$' "$log" | grep -vE "($expect)" | head -n 60 >&2
    return 1
  fi
  if [[ $rc -ne 0 && $failures -eq 0 ]]; then
    echo "[profiles] $name @ $width: $(basename "$1") exited $rc without a test failure:" >&2
    tail -n 20 "$log" >&2
    return 1
  fi
  echo "$refusals"
}

status=0
for r in "${runs[@]}"; do
  IFS='|' read -r name width expect <<<"$r"
  [[ -n "$expect" ]] || expect=""
  # The regex keeps its own |: everything after the second field.
  expect="${r#*|*|}"
  t=$SECONDS
  n_ops=$(check "$name" "$width" "$expect" "$logs/ops.log" "$build/tests/test_ops" --gtest_filter="$ops_filter") || status=1
  n_model=$(check "$name" "$width" "$expect" "$logs/model.log" "$build/tests/test_model_forward" --gtest_filter="$model_filter") || status=1
  passed=$(grep -hoE '\[  PASSED  \] [0-9]+' "$logs/ops.log" "$logs/model.log" | awk '{s += $4} END {print s + 0}')
  printf '[profiles] %-24s LP_NATIVE_VECTOR_WIDTH=%s: %s passed, refused as expected: %s op tests, %s model tests (%d s)\n' \
    "$name" "$width" "$passed" "${n_ops:-0}" "${n_model:-0}" $((SECONDS - t)) >&2
done
exit "$status"
