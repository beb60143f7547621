#!/usr/bin/env bash
# Throughput of the step loop (benches/dem.rs) with 1 and 2 threads, with peak RSS.
#   bash benches/run_benches.sh [CASES...]      (default: ucs A B B1 B1dry)
# The peers' numbers for A and B come from ../shared/bench/peers (results/summary.md).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --benches >/dev/null 2>&1
bin=$(ls -t target/release/deps/dem-* | grep -v '\.d$' | head -1)
cases=("$@")
[ ${#cases[@]} -eq 0 ] && cases=(ucs A B B1 B1dry)
for case in "${cases[@]}"; do
  for t in 1 2; do
    /usr/bin/time -f "peak_rss_kb=%M" "$bin" $case $t 2>&1 | tr '\n' ' '
    echo
  done
done
