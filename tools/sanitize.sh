#!/usr/bin/env bash
# AddressSanitizer + UndefinedBehaviorSanitizer run: configures build-asan/ (gcc, -O1 -g,
# -fsanitize=address,undefined -fno-sanitize-recover=all), builds what the chosen tests need and
# runs the host-side suites (io, eval, select, quant and the quantized-file reader, safetensors,
# checkpoints, the eval CLI, the view page's parts) and the tiny-model GPU tests on lavapipe
# (runtime, model forward, infer and reconstruct CLIs).
# Exits non-zero on any sanitizer report or failing test; the logs are in build-asan/sanitize/.
#   tools/sanitize.sh            configure (once) + build + test
#   VGGT_EDGE_SANITIZE_JOBS=N    build jobs (default: nproc)
# Leaks inside Mesa, LLVM, the Vulkan loader and the validation layer are suppressed by library
# (tools/sanitize/lsan.supp), never ours. Cost on 2 cores (Debian 12, gcc 12): the build is ~38
# CPU-minutes from a clean tree (~20 min wall; the CLI's CLI11-heavy files are half of it), the
# tests ~7 min (test_reconstruct ~3 of them, test_infer_cli ~1.5, test_quant and test_model_forward
# ~45 s each).
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${VGGT_EDGE_SANITIZE_BUILD_DIR:-$root/build-asan}"
jobs="${VGGT_EDGE_SANITIZE_JOBS:-$(nproc)}"
logs="$build/sanitize"
log() { printf '[sanitize] %s\n' "$*" >&2; }

# Binaries and the gtest filter each runs with. Left out, to fit the time budget: test_ops (every
# kernel at many shapes: ~4x the rest under ASan; its host code is the ops' argument checks) and the
# full-size model tests (1B memory plan, real-width blocks and grids), whose code paths the tiny
# model takes at a fraction of the time. test_profile is also out (its tiny run repeats the forward).
suites=(
  "test_eval_io:*"
  "test_eval:*"
  "test_safetensors:*"
  "test_model_io:*"
  "test_preprocess:*"
  "test_select:*"
  "test_quant:*"
  "test_quant_file:*"
  "test_runtime:*"
  "test_model_forward:*TinyA*:*Geometry*:*Residency*:-*MemoryOnly1B*:*RealWidth*:*RealGrid*"
  "test_infer_cli:*"
  "test_reconstruct:*"
  "test_view:ViewUnits.*"
)
targets=(vggt-edge make_random_checkpoint)
for s in "${suites[@]}"; do targets+=("${s%%:*}"); done

if [[ ! -f "$build/CMakeCache.txt" ]]; then
  # Warnings are the Release build's job (-Werror there); GCC 12 reports false positives under
  # the sanitizers' instrumentation (-Wmaybe-uninitialized, -Wstringop-overflow).
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=g++ \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
    -DCMAKE_CXX_FLAGS="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer" \
    -DVGGT_EDGE_WERROR=OFF >/dev/null
fi
start=$SECONDS
cmake --build "$build" --parallel "$jobs" --target "${targets[@]}"
log "build: $((SECONDS - start)) s"

# halt_on_error + exitcode: the first report ends the process with 66, which no test uses.
export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:exitcode=66:detect_stack_use_after_return=0:check_initialization_order=1:strict_init_order=1"
export LSAN_OPTIONS="suppressions=$root/tools/sanitize/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:exitcode=66"
export VGGT_EDGE_VALIDATE=1  # as in the normal suite (tests fail on validation messages)

mkdir -p "$logs"
# The loader unloads the driver and the layer in vkDestroyInstance, before LeakSanitizer looks:
# keep_loaded.c (its comment says why) keeps them, so their allocations are not leaks of unknown origin.
gcc -shared -fPIC -O1 -o "$logs/keep_loaded.so" "$root/tools/sanitize/keep_loaded.c" -ldl
# The ASan runtime first (it must be the first library), then the shim; children (the CLI tests
# run vggt-edge) inherit both.
export LD_PRELOAD="$(gcc -print-file-name=libasan.so) $logs/keep_loaded.so"
failed=()
report() {  # name log rc
  if grep -qE "ERROR: (Address|Leak)Sanitizer|runtime error:|UndefinedBehaviorSanitizer" "$2"; then
    log "$1: SANITIZER REPORT (exit $3), see $2"
    grep -m3 -E "ERROR: (Address|Leak)Sanitizer|runtime error:|SUMMARY" "$2" >&2 || true
    failed+=("$1")
  elif [[ $3 -ne 0 ]]; then
    log "$1: FAILED (exit $3), see $2"
    failed+=("$1")
  else
    log "$1: ok ($4 s)"
  fi
}
tests_start=$SECONDS
for s in "${suites[@]}"; do
  bin="${s%%:*}" filter="${s#*:}"
  t0=$SECONDS rc=0
  # From the build's tests folder, as ctest runs them (relative outputs land there).
  (cd "$build/tests" && "./$bin" --gtest_filter="$filter" --gtest_brief=1) >"$logs/$bin.log" 2>&1 || rc=$?
  report "$bin" "$logs/$bin.log" "$rc" "$((SECONDS - t0))"
done
# The eval CLI end to end (ctest's own entries: pass/fail expressions on its output).
rc=0
ctest --test-dir "$build" -R '^EvalCli\.' --output-on-failure >"$logs/eval_cli.log" 2>&1 || rc=$?
report "EvalCli (ctest)" "$logs/eval_cli.log" "$rc" "-"
log "tests: $((SECONDS - tests_start)) s, total: $((SECONDS - start)) s"

if ((${#failed[@]})); then
  log "FAILED: ${failed[*]}"
  exit 1
fi
log "no sanitizer reports, every test passed"
