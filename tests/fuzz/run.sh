#!/usr/bin/env bash
# Runs every fuzz target of a fuzz build (make fuzz, make test; docs/fuzzing.md) for RUNS executions
# each, one after the other, one process each: bin/fuzz_<name> from its seeds corpus/<name>/, with a
# timeout per input and leak detection. New inputs go to BUILD/fuzz-corpus/<name>/, kept between
# runs, or with a fixed SEED (make test) to a fresh BUILD/fuzz-corpus-<SEED>/<name>/, so that the run
# repeats; the seeds in the source tree are never written. Crashes go to BUILD/fuzz-artifacts/.
# Prints one line per target: executions, wall time, its log (BUILD/fuzz-logs[-SEED]/). Exits non-zero
# when a target fails.
# Usage: tests/fuzz/run.sh BUILD RUNS [SEED] [NAME...]   (SEED 0: libFuzzer picks one)
# FUZZ_MAX_TIME=S stops each target after S seconds if RUNS is not reached by then (the line says so).
# FUZZ_TIMEOUT=S: the time one input may take before it counts as a hang (default 1 s).
set -euo pipefail
build=$1 runs=$2
shift 2
seed=0
if [ $# -gt 0 ]; then seed=$1; shift; fi
src=$(cd "$(dirname "$0")" && pwd)
names=("$@")
if [ ${#names[@]} -eq 0 ]; then
  for exe in "$build"/bin/fuzz_*; do names+=("${exe##*/fuzz_}"); done
fi
work=$build/fuzz-corpus logs=$build/fuzz-logs
if [ "$seed" != 0 ]; then
  work=$build/fuzz-corpus-$seed logs=$build/fuzz-logs-$seed
  rm -rf "$work"
fi
mkdir -p "$build/fuzz-artifacts" "$logs"
# The file loaders' targets write every input to a file: into memory where there is a tmpfs.
if [ -z "${TMPDIR:-}" ] && [ -d /dev/shm ] && [ -w /dev/shm ]; then export TMPDIR=/dev/shm; fi
status=0
for name in "${names[@]}"; do
  mkdir -p "$work/$name"
  log="$logs/$name.log"
  start=$EPOCHREALTIME
  if ASAN_OPTIONS=detect_leaks=1 "$build/bin/fuzz_$name" -runs="$runs" -seed="$seed" -timeout="${FUZZ_TIMEOUT:-1}" \
       -rss_limit_mb=2048 -print_final_stats=1 -max_total_time="${FUZZ_MAX_TIME:-0}" -artifact_prefix="$build/fuzz-artifacts/$name-" \
       "$work/$name" "$src/corpus/$name" >"$log" 2>&1; then
    result=ok
  else
    result=FAILED
    status=1
  fi
  end=$EPOCHREALTIME
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  printf 'fuzz_%-14s %-6s %10s execs %8.1f s  (%s)\n' "$name" "$result" "${execs:-?}" \
    "$(awk "BEGIN { print $end - $start }")" "$log"
  if [ "$result" = FAILED ]; then grep -E "^==[0-9]+==ERROR|SUMMARY|Test unit written|timeout|internal error|terminate" "$log" | head -8 >&2 || true; fi
done
exit $status
