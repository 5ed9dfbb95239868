#!/usr/bin/env bash
# Checks the test fixtures in tests/fixtures/ against the SHA-256 sums their README lists.
#   usage: scripts/check_fixtures.sh
set -euo pipefail
cd "$(dirname "$0")/../tests/fixtures"
# The table rows "| folder/file | bytes | sha256 |" and the merges file's sum given in its text.
{
  sed -n 's/^| \([a-z_0-9]*\/[a-z_0-9.]*\) | [0-9]* | \([0-9a-f]\{64\}\) |$/\2  \1/p' README.md
  echo "924691ac288e54409236115652ad4aa250f48203de50a9e4722a6ecd48d6804a  clip_tokenizer/bpe_simple_vocab_16e6.txt.gz"
} | sha256sum --check --strict
