#!/usr/bin/env bash
# The 1000-point sweep benchmark (not a test): builds c40emu, runs bench/sweep-1000.toml on
# all cores (or JOBS=N) and prints the wall time and points per second. Output in
# target/sweep-1000/ (sweep.csv, sweep.json, stability and spread plots).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
out=target/sweep-1000
rm -rf "$out"
start=$(date +%s.%N)
target/release/c40emu sweep bench/sweep-1000.toml --no-progress --out "$out" ${JOBS:+--jobs "$JOBS"}
end=$(date +%s.%N)
echo "wall $(awk "BEGIN{printf \"%.1f\", $end - $start}") s for $(($(wc -l < "$out/sweep.csv") - 1)) points on $(nproc) cores"
