#!/usr/bin/env bash
# tests/fuzz/run_fuzz.sh BUILD SECONDS [TARGET...] — runs each fuzz target (default: all of
# them, in the order of tests/fuzz/CMakeLists.txt) for SECONDS on its seed corpus
# tests/fuzz/corpus/<target>/ (docs/fuzzing.md). `make fuzz` calls it after building BUILD.
#
# Per target, under BUILD/fuzz/<target>/: corpus/ (what the fuzzer adds: kept between runs, so
# longer runs build on earlier ones, never written into the repository's seeds), crashes/ (a
# crashing, leaking, hanging or memory-exhausting input, libFuzzer's crash-*/leak-*/timeout-*/
# oom-* files) and last.log. One line per target: seconds, executions, the corpus size, the
# crash file if any. Every run is appended to BUILD/fuzz/totals.tsv (date, target, seconds,
# executions, result), so the time and executions per target add up over many runs.
# FUZZ_SEED (environment): libFuzzer's -seed, so a run repeats its mutations (make test sets
# it: the tests' short run explores the same inputs on every run, up to the machine's speed);
# unset, every run starts from a new random seed.
# Exit status 1 when any target found something (the crash files and the log's report are
# printed), 2 on a usage error.
set -uo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
if (($# < 2)); then
  echo "usage: tests/fuzz/run_fuzz.sh BUILD SECONDS [TARGET...]" >&2
  exit 2
fi
build=$(cd "$1" && pwd) || exit 2
seconds=$2
shift 2
[[ $seconds =~ ^[1-9][0-9]*$ ]] || { echo "run_fuzz.sh: error: SECONDS '$seconds' is not a positive integer" >&2; exit 2; }
targets=("$@")
if ((${#targets[@]} == 0)); then
  # The list in tests/fuzz/CMakeLists.txt is the one list of targets.
  read -r -a targets < <(sed -n '/^set(SLABFARM_FUZZ_TARGETS/,/)/p' "$here/CMakeLists.txt" |
                         tr -d '()' | sed 's/^set *SLABFARM_FUZZ_TARGETS//' | tr '\n' ' ')
fi

# Every report aborts (a crash file, exit status != 0); stacks symbolized by llvm-symbolizer.
export ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1:allocator_may_return_null=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$here/lsan.supp:print_suppressions=0}
symbolizer=$(command -v llvm-symbolizer || command -v llvm-symbolizer-14 || echo /usr/lib/llvm-14/bin/llvm-symbolizer)
[[ -x $symbolizer ]] && export ASAN_SYMBOLIZER_PATH=$symbolizer

totals=$build/fuzz/totals.tsv
mkdir -p "$build/fuzz"
found=()
for t in "${targets[@]}"; do
  bin=$build/bin/fuzz_$t
  seeds=$here/corpus/$t
  work=$build/fuzz/$t
  [[ -x $bin ]] || { echo "run_fuzz.sh: error: $bin is not built (make fuzz builds it)" >&2; exit 2; }
  [[ -d $seeds ]] || { echo "run_fuzz.sh: error: no seed corpus $seeds" >&2; exit 2; }
  mkdir -p "$work/corpus" "$work/crashes"
  stamp=$(mktemp "$work/.run-XXXXXX")
  # -timeout: an input taking 30 s is a hang; -rss_limit_mb: a decoder must not need 2 GB
  # for any input (limits before allocation); the outer timeout only guards the script.
  timeout $((seconds + 300)) "$bin" -max_total_time="$seconds" ${FUZZ_SEED:+-seed="$FUZZ_SEED"} -timeout=30 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="$work/crashes/" "$work/corpus" "$seeds" >"$work/last.log" 2>&1
  rc=$?
  runs=$(awk '/stat::number_of_executed_units/ {print $NF}' "$work/last.log" | tail -1)
  took=$(awk '/^Done [0-9]+ runs in/ {print $5}' "$work/last.log" | tail -1)
  new=$(find "$work/crashes" -type f -newer "$stamp" | sort)
  rm -f "$stamp"
  size=$(find "$work/corpus" -type f | wc -l)
  if ((rc != 0)) || [[ -n $new ]]; then
    result="FOUND (exit $rc): ${new:-no crash file, see $work/last.log}"
    found+=("$t")
  else
    result="nothing found"
  fi
  printf 'fuzz %-18s %5s s  %10s runs  corpus %5s  %s\n' "$t" "${took:-$seconds}" "${runs:-?}" "$size" "$result"
  printf '%s\t%s\t%s\t%s\t%s\n' "$(date -u +%FT%TZ)" "$t" "${took:-$seconds}" "${runs:-0}" \
    "$([[ $result == "nothing found" ]] && echo ok || echo found)" >>"$totals"
  if [[ $result != "nothing found" ]]; then
    grep -E -A30 '^==[0-9]+==ERROR|runtime error|^SUMMARY|deadly signal|Timeout|out-of-memory' "$work/last.log" | head -60
  fi
done
if ((${#found[@]})); then
  echo "make fuzz: found something in: ${found[*]} (crash files under $build/fuzz/<target>/crashes/)"
  exit 1
fi
echo "make fuzz: ${#targets[@]} targets, ${seconds} s each, nothing found"
