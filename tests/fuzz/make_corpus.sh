#!/usr/bin/env bash
# Regenerates the seed corpora tests/fuzz/corpus/<target>/ with the fuzz build's seed writer
# (tests/fuzz/seed_writer.cc: small valid files made by the project's own writers, and malformed
# variants). Run after a writer's format changes; commit the result.
#   tests/fuzz/make_corpus.sh [BUILD_DIR]     (default build-fuzz, built by scripts/fuzz.sh)
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
build="${1:-$root/build-fuzz}"
writer="$build/tests/fuzz/fuzz_seed_writer"
[[ -x "$writer" ]] || { echo "make_corpus.sh: no $writer; build it with: ninja -C $build fuzz_targets" >&2; exit 1; }
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
# The seed writer is an ASan build like the targets; its HDF5 and libtorch start-up allocations
# are not leaks of the writer's.
ASAN_OPTIONS=detect_leaks=0 "$writer" "$out"
rm -rf "$root/tests/fuzz/corpus"
mkdir -p "$root/tests/fuzz/corpus"
cp -r "$out"/. "$root/tests/fuzz/corpus/"
du -sh "$root/tests/fuzz/corpus"
for d in "$root"/tests/fuzz/corpus/*/; do echo "$(basename "$d"): $(ls "$d" | wc -l) seeds, $(du -sb "$d" | cut -f1) bytes"; done
