#!/usr/bin/env bash
# libFuzzer run of the file parsers (tests/fuzz/fuzz_<target>.cpp: safetensors, quantised-file
# metadata, config.json, TUM trajectories, SLAM dataset folders, COLMAP models (text, binary), PLY, embeddings
# files, frame lists). Configures build-fuzz/ with clang (-DVGGT_EDGE_FUZZ=ON: ASan + UBSan +
# coverage on every library), builds only the fuzz targets, runs each for SECONDS from its seed
# corpus (tests/data/fuzz/<target>/, copied: the committed corpus is never modified), prints the
# executions and findings per target, and exits non-zero on any crash, leak, UB report, timeout
# or out-of-memory. A finding's input is kept in build-fuzz/findings/<target>/ with the command
# that replays it (VGE_FUZZ_VERBOSE=1 also prints why each input was rejected).
#   tools/fuzz.sh [SECONDS_PER_TARGET] [TARGET...]   default 30 s, every target
#   VGGT_EDGE_FUZZ_RUNS=N     also stop each target after N executions (-runs=N)
#   VGGT_EDGE_JOBS=N          build jobs (default: nproc)
# Needs clang, libclang-rt (libFuzzer, sanitizer runtimes) and libomp (the project's OpenMP
# under clang): Debian 12 clang-14, libclang-rt-14-dev, libomp-14-dev.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${VGGT_EDGE_FUZZ_BUILD_DIR:-$root/build-fuzz}"
jobs="${VGGT_EDGE_JOBS:-$(nproc)}"
all_targets=(safetensors quantized_file config_json tum_trajectory slam_dataset colmap colmap_binary ply embeddings frame_list)
log() { printf '[fuzz] %s\n' "$*" >&2; }
pick() { for c in "$@"; do command -v "$c" >/dev/null && { echo "$c"; return; }; done; }

# Each input family's dictionary (tests/fuzz/dict/): tokens the mutations would rarely spell.
dict_for() {
  case "$1" in
    safetensors | embeddings | config_json) echo json ;;
    quantized_file) echo quantized_file ;;
    ply) echo ply ;;
    *) echo text ;;
  esac
}

configure_and_build() {
  local cc cxx
  cc="$(pick clang clang-14)" cxx="$(pick clang++ clang++-14)"
  [[ -n "$cc" && -n "$cxx" ]] || { log "clang is not installed (Debian 12: clang-14 libclang-rt-14-dev libomp-14-dev)"; exit 2; }
  if [[ ! -f "$build/CMakeCache.txt" ]]; then
    # Tests off: the targets need only the host-only libraries, and the test support's Vulkan
    # runtime uses std::source_location, which clang 14 with libstdc++ 12 cannot compile.
    # Warnings are the gcc build's job (-Werror there); clang's own would only stop the fuzzing.
    CC="$cc" CXX="$cxx" cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DVGGT_EDGE_FUZZ=ON -DVGGT_EDGE_BUILD_TESTS=OFF -DVGGT_EDGE_WERROR=OFF >/dev/null
  fi
  local start=$SECONDS
  cmake --build "$build" --parallel "$jobs" --target vge_fuzz
  log "build: $((SECONDS - start)) s"
}

stat() { grep -m1 "^stat::$1:" "$2" | awk '{print $2}'; }
row() { printf '%-16s %12s %8s %10s %8s  %s\n' "$@" >&2; }

# fuzz_one TARGET SECONDS SCRATCH: one target from a copy of its corpus; returns 1 on a finding.
fuzz_one() {
  local t="$1" seconds="$2" scratch="$3"
  local corpus="$scratch/corpus/$t" artifacts="$scratch/artifacts/$t/" runlog="$scratch/$t.log"
  mkdir -p "$corpus" "$artifacts" "$scratch/tmp/$t"
  cp "$root/tests/data/fuzz/$t"/* "$corpus/"
  local args=(-max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 -print_final_stats=1
              -artifact_prefix="$artifacts" -dict="$root/tests/fuzz/dict/$(dict_for "$t").dict")
  [[ -n "${VGGT_EDGE_FUZZ_RUNS:-}" ]] && args+=(-runs="$VGGT_EDGE_FUZZ_RUNS")
  local t0=$SECONDS rc=0
  # TMPDIR: the targets' scratch files (tests/fuzz/fuzz_util.h) stay under ours.
  TMPDIR="$scratch/tmp/$t" "$build/tests/fuzz/fuzz_$t" "${args[@]}" "$corpus" >"$runlog" 2>&1 || rc=$?
  local elapsed=$((SECONDS - t0)) execs rate units found=() a
  execs="$(stat number_of_executed_units "$runlog")" rate="$(stat average_exec_per_sec "$runlog")"
  units="$(find "$corpus" -type f | wc -l)"
  for a in "$artifacts"*; do [[ -e "$a" ]] && found+=("$(basename "$a")"); done
  if ((rc == 0 && ${#found[@]} == 0)); then
    row "$t" "${execs:-?}" "$elapsed" "${rate:-?}" "$units" none
    return 0
  fi
  local keep="$build/findings/$t"
  mkdir -p "$keep"
  cp "$runlog" "$keep/fuzz.log"
  for a in "${found[@]}"; do cp "$artifacts$a" "$keep/"; done
  row "$t" "${execs:-?}" "$elapsed" "${rate:-?}" "$units" "FAILED (exit $rc): ${found[*]:-no input saved}"
  grep -m4 -E "^==[0-9]+==ERROR|runtime error:|^SUMMARY|uncaught exception|terminate called|what\(\)|out-of-memory" \
    "$runlog" | sed 's/^/    /' >&2 || true
  for a in "${found[@]}"; do log "  replay: $build/tests/fuzz/fuzz_$t $keep/$a"; done
  log "  log: $keep/fuzz.log"
  return 1
}

# The whole run in a function: bash has read all of it before it starts, so editing (or
# checking out) this file while a long run goes on cannot change what the run does.
main() {
  local seconds="${1:-30}"
  shift || true
  [[ "$seconds" =~ ^[0-9]+$ && "$seconds" -gt 0 ]] || { log "SECONDS_PER_TARGET must be a positive integer, got '$seconds'"; exit 2; }
  local targets=("$@") t
  ((${#targets[@]})) || targets=("${all_targets[@]}")
  for t in "${targets[@]}"; do
    [[ -d "$root/tests/data/fuzz/$t" ]] || { log "unknown target '$t' (${all_targets[*]})"; exit 2; }
  done
  configure_and_build

  # The path-taking readers' scratch files are rewritten at every execution: in memory
  # (/dev/shm) that is ~10x faster than on a disk mounted with discard.
  local scratch_root="${TMPDIR:-/tmp}"
  [[ -d /dev/shm && -w /dev/shm ]] && scratch_root=/dev/shm
  scratch="$(mktemp -d "$scratch_root/vge-fuzz.XXXXXX")"
  trap 'rm -rf "$scratch"' EXIT
  # Every report is fatal (UBSan also stops by itself: -fno-sanitize-recover=all); libFuzzer
  # checks for leaks after each new input. Symbolised stacks for the log.
  export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:symbolize=1"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
  local symbolizer
  symbolizer="${ASAN_SYMBOLIZER_PATH:-$(pick llvm-symbolizer llvm-symbolizer-14 /usr/lib/llvm-14/bin/llvm-symbolizer)}"
  [[ -n "$symbolizer" ]] && export ASAN_SYMBOLIZER_PATH="$symbolizer"

  local failed=()
  row target executions seconds exec/s corpus findings
  for t in "${targets[@]}"; do
    fuzz_one "$t" "$seconds" "$scratch" || failed+=("$t")
  done
  if ((${#failed[@]})); then
    log "FAILED: ${failed[*]}"
    exit 1
  fi
  log "no findings in ${#targets[@]} targets (${seconds} s each)"
}

main "$@"
