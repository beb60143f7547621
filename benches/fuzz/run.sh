#!/usr/bin/env bash
# Fuzz the pipeline parser and the archive readers with cargo-fuzz (libFuzzer):
#
#   benches/fuzz/run.sh [PIPELINE_RUNS [ARCHIVE_RUNS]]     (defaults 1000000 and 400000)
#
# from the repository root or anywhere. Needs `cargo install cargo-fuzz` and the release binary
# (`cargo build --release`). libFuzzer's instrumentation uses flags of the nightly compiler,
# which the stable toolchain accepts with RUSTC_BOOTSTRAP=1. The archive target's seeds are the
# files of a tiny run made here (run.h5, events.parquet, series.parquet and a checkpoint.h5
# taken while it ran); the pipeline target's are the shipped and the bad test pipelines plus
# the inputs in corpus/pipeline. New inputs go to corpus/*/generated (not kept in git), found
# crashes to benches/fuzz/artifacts/. Set SKIP_PIPELINE=1 to fuzz the archive readers alone, and
# ARCHIVE_FLAGS to pass libFuzzer more flags for them, such as fork mode that goes on past a
# finding: ARCHIVE_FLAGS="-fork=1 -ignore_timeouts=1 -ignore_crashes=1 -timeout=10".
# DEMPIPE_FUZZ_FILE=run.h5 (or events.parquet, series.parquet, checkpoint.h5) fuzzes that file
# alone, so that each reader's count is known; without it the input's first byte picks the file.
set -euo pipefail
cd "$(dirname "$0")/../.."
PIPELINE_RUNS=${1:-1000000}
ARCHIVE_RUNS=${2:-400000}
BIN=${BIN:-${CARGO_TARGET_DIR:-target}/release/dempipe}
FUZZ=benches/fuzz
export RUSTC_BOOTSTRAP=1
# The vendored HDF5 builds with pip's cmake (make setup-build installs it in .venv).
export PATH="$PWD/.venv/bin:$PATH"

gen=$FUZZ/corpus/pipeline/generated
rm -rf "$gen" && mkdir -p "$gen"
cp pipelines/*.yaml tests/pipelines/bad/*.yaml "$gen"/

# A tiny run with a checkpoint file copied while it runs.
seed=$(mktemp -d)
trap 'rm -rf "$seed"' EXIT
cat > "$seed/tiny.yaml" <<'YAML'
name: tiny
seed: 3
specimen: {width: 12 mm, height: 24 mm, rmin: 0.5 mm, rmax: 1.0 mm}
scene: ucs
loading: {velocity: 2 m/s, max_steps: 40000}
record: {series_every: 200, frame_every: 10000, checkpoint_every: 5000, interactions: true}
YAML
"$BIN" --quiet --threads 1 --out "$seed/out" run "$seed/tiny.yaml" &
pid=$!
while [ ! -f "$seed/out/tiny/checkpoint.h5" ]; do sleep 0.01; done
sleep 0.05
cp "$seed/out/tiny/checkpoint.h5" "$seed/checkpoint.h5"
wait $pid
cp "$seed/checkpoint.h5" "$seed/out/tiny/checkpoint.h5"
agen=$FUZZ/corpus/archive/generated
rm -rf "$agen" && mkdir -p "$agen"
i=0
for f in run.h5 events.parquet series.parquet checkpoint.h5; do
  { printf "\\x$(printf %02x $i)"; cat "$seed/out/tiny/$f"; } > "$agen/seed_$f"
  i=$((i + 1))
done
max=$(( $(wc -c < "$seed/out/tiny/run.h5") + 4096 ))

cd $FUZZ
[ -n "${SKIP_PIPELINE:-}" ] || env -u CARGO_TARGET_DIR cargo fuzz run --fuzz-dir . --sanitizer none pipeline corpus/pipeline/generated corpus/pipeline -- -runs="$PIPELINE_RUNS" -max_len=8192 2>&1 | grep -v '^ *at \|^ *[0-9]*: ' | tail -n 12
DEMPIPE_FUZZ_RUN="$seed/out/tiny" env -u CARGO_TARGET_DIR cargo fuzz run --fuzz-dir . --sanitizer none archive corpus/archive/generated corpus/archive -- \
  -runs="$ARCHIVE_RUNS" -max_len="$max" ${ARCHIVE_FLAGS:-} 2>&1 | grep -v '^ *at \|^ *[0-9]*: ' | tail -n 12
