#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan; tests/fuzz/) and runs each for a while on a
# copy of its seed corpus, then prints one summary line per target. See --help.
set -euo pipefail

root="$(cd "$(dirname "$0")/.." && pwd)"
seconds=60
jobs=1
keep_going=0
build="$root/build-fuzz"
work=""
targets=()

usage() {
  cat <<EOF
usage: scripts/fuzz.sh [--seconds N] [--jobs J] [--keep-going] [--work DIR] [--build DIR] [--list] [TARGET...]

Fuzzes every reader of outside input with libFuzzer (one target per reader: tests/fuzz/README.md).
Configures and builds the fuzz build first when needed (clang, -DLCAGENT_FUZZ=ON, into
build-fuzz/), then runs each TARGET (default: all of them, one after the other) for N seconds on
a copy of its seed corpus tests/fuzz/corpus/TARGET/ (with the dictionary tests/fuzz/dict/TARGET.dict
when there is one). Nothing is written into the source tree.

  --seconds N   how long each target runs (default 60)
  --jobs J      parallel fuzzing processes per target (libFuzzer's -fork=J; default 1)
  --keep-going  do not stop a target at its first finding (fork mode, crashes, hangs and
                out-of-memory inputs kept and counted): for long runs, where one known finding
                (a library's own, see the report) would otherwise end the run early
  --work DIR    where the corpora, logs and crash artifacts go
                (default \${TMPDIR:-/tmp}/lcagent-fuzz/<date-time>)
  --build DIR   the fuzz build directory (default build-fuzz)
  --list        print the target names and exit
  -h, --help    this text

Every run uses -rss_limit_mb=2048 -malloc_limit_mb=1024 (an allocation of absurd size is a
finding), -timeout=25 (an input that takes longer is a hang) and -print_final_stats=1. A crash,
leak, out-of-memory, hang or an exception other than lcagent::Error is a finding: libFuzzer keeps
the input under WORK/TARGET/artifacts/ (reproduce: build-fuzz/tests/fuzz/fuzz_TARGET FILE).

Output, one line per target:
  TARGET  execs  exec/s  cov  ft  corpus SEEDS->FILES  findings N  [artifacts DIR]
where cov/ft are libFuzzer's edge coverage and features at the end, and FILES the corpus size
after the run (the seeds plus the inputs libFuzzer added). Fork mode (--jobs > 1, --keep-going)
counts cov/ft its own way: compare them only between runs of the same mode. Exit status 1 if any target had a finding.

Examples:
  scripts/fuzz.sh --seconds 600                        every target for 10 minutes
  scripts/fuzz.sh --seconds 120 safetensors video      two targets
  nice -n 19 scripts/fuzz.sh --jobs 2 store_shard      both cores on one target
EOF
}

list_targets() {
  sed -n 's/^lcagent_fuzz_target(\([a-z_0-9]*\).*/\1/p' "$root/tests/fuzz/CMakeLists.txt"
}

while [[ $# -gt 0 ]]; do
  case "$1" in
    --seconds) seconds="$2"; shift 2 ;;
    --jobs) jobs="$2"; shift 2 ;;
    --keep-going) keep_going=1; shift ;;
    --work) work="$2"; shift 2 ;;
    --build) build="$2"; shift 2 ;;
    --list) list_targets; exit 0 ;;
    -h|--help) usage; exit 0 ;;
    -*) echo "fuzz.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
    *) targets+=("$1"); shift ;;
  esac
done
[[ "$seconds" =~ ^[0-9]+$ && "$seconds" -gt 0 ]] || { echo "fuzz.sh: --seconds needs a positive integer" >&2; exit 2; }
[[ "$jobs" =~ ^[0-9]+$ && "$jobs" -gt 0 ]] || { echo "fuzz.sh: --jobs needs a positive integer" >&2; exit 2; }
mapfile -t all < <(list_targets)
[[ ${#targets[@]} -gt 0 ]] || targets=("${all[@]}")
for t in "${targets[@]}"; do
  printf '%s\n' "${all[@]}" | grep -qx "$t" || { echo "fuzz.sh: no target '$t' (--list shows them)" >&2; exit 2; }
done

# Build (configure once; ninja is a no-op when nothing changed).
if [[ ! -f "$build/build.ninja" ]]; then
  command -v clang++ >/dev/null || { echo "fuzz.sh: clang++ is missing (Debian: apt-get install clang)" >&2; exit 1; }
  CC=clang CXX=clang++ cmake -S "$root" -B "$build" -G Ninja -DLCAGENT_FUZZ=ON -DLCAGENT_BENCH=OFF -DLCAGENT_MPI=ON >/dev/null
fi
ninja -C "$build" fuzz_targets | tail -1

work="${work:-${TMPDIR:-/tmp}/lcagent-fuzz/$(date +%Y%m%d-%H%M%S)}"
mkdir -p "$work"
echo "fuzz.sh: ${#targets[@]} target(s), ${seconds} s each, ${jobs} job(s); work dir $work"

# One thread per process for libtorch's targets; leaks are checked per input by libFuzzer, less
# the libraries' own (tests/fuzz/lsan.supp says which and why).
export OMP_NUM_THREADS=1
export LSAN_OPTIONS="suppressions=$root/tests/fuzz/lsan.supp:print_suppressions=0${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
findings_total=0
for t in "${targets[@]}"; do
  dir="$work/$t"
  mkdir -p "$dir/corpus" "$dir/artifacts"
  seeds=0
  # The seeds, and the inputs earlier runs found that became fixes (tests/fuzz/regressions/).
  for src in "$root/tests/fuzz/corpus/$t" "$root/tests/fuzz/regressions/$t"; do
    if [[ -d "$src" ]]; then
      cp "$src"/* "$dir/corpus/" 2>/dev/null || true
      seeds=$((seeds + $(find "$src" -type f | wc -l)))
    fi
  done
  args=(-max_total_time="$seconds" -print_final_stats=1 -rss_limit_mb=2048 -malloc_limit_mb=1024 -timeout=25
        -artifact_prefix="$dir/artifacts/")
  [[ -f "$root/tests/fuzz/dict/$t.dict" ]] && args+=(-dict="$root/tests/fuzz/dict/$t.dict")
  if [[ "$jobs" -gt 1 || $keep_going -eq 1 ]]; then
    args+=(-fork="$jobs")
    [[ $keep_going -eq 1 ]] && args+=(-ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1)
  fi
  set +e
  (cd "$dir" && "$build/tests/fuzz/fuzz_$t" "${args[@]}" "$dir/corpus" >"$dir/log.txt" 2>&1)
  rc=$?
  set -e
  log="$dir/log.txt"
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  # The last status line: "#N ... cov: C ft: F corp: ..." (fork mode: "#N: cov: C ft: F ...").
  status=$(grep -E '^#[0-9]+.* cov: ' "$log" | tail -1 || true)
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$status")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$status")
  if [[ -z "$execs" ]]; then  # fork mode prints no final stats: its last status line's count and time
    execs=$(sed -n 's/^#\([0-9]*\).*/\1/p' <<<"$status")
    secs=$(sed -n 's/.* time: \([0-9]*\)s.*/\1/p' <<<"$status")
    [[ -n "$execs" && -n "$secs" && "$secs" -gt 0 ]] && rate=$((execs / secs))
  fi
  files=$(find "$dir/corpus" -type f | wc -l)
  findings=$(find "$dir/artifacts" -type f \( -name 'crash-*' -o -name 'leak-*' -o -name 'oom-*' -o -name 'timeout-*' \) | wc -l)
  if [[ $rc -ne 0 && $findings -eq 0 ]]; then findings=1; fi  # stopped for another reason: see the log
  findings_total=$((findings_total + findings))
  line=$(printf '%-16s execs %-10s exec/s %-7s cov %-6s ft %-7s corpus %s->%s  findings %s' "$t" "${execs:-?}" \
         "${rate:-?}" "${cov:-?}" "${ft:-?}" "$seeds" "$files" "$findings")
  [[ $findings -gt 0 ]] && line+="  [artifacts $dir/artifacts, log $log]"
  echo "$line" | tee -a "$work/summary.txt"
done
echo "fuzz.sh: summary in $work/summary.txt"
[[ $findings_total -eq 0 ]]
