#!/usr/bin/env bash
# Size and speed of `drivelanes report` (report.png beside this script is the README's picture of
# one; the README says how it is made) for a 216-case study: the default study with 12 seeds,
# its cases cut to 12 s (2 s after the transient), series for the 18 seed-1 cases, and the modal
# tables beside it. The run itself is not timed; the report is written three times and each wall
# time printed with the file's size.
#
#   bash benches/report.sh            # builds the release binary first
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-/tmp}"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
./target/release/drivelanes run --backend cpu -q --out "$out/run" \
    --set study.duration_s=12 --set matrix.seeds=12 --series seed=1 > /dev/null
./target/release/drivelanes modal nrel5mw-ripple --set study.duration_s=12 --set matrix.seeds=12 \
    --out "$out/run/modal" > /dev/null
cases=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['cases']['total'])" "$out/run/_manifest.json")
for i in 1 2 3; do
    start=$(date +%s.%N)
    ./target/release/drivelanes report "$out/run" > /dev/null
    end=$(date +%s.%N)
    size=$(stat -c %s "$out/run/report.html")
    python3 -c "import sys; print(f'{int(sys.argv[1])} cases: report {float(sys.argv[3]) - float(sys.argv[2]):.2f} s, {int(sys.argv[4]) / 1e6:.2f} MB')" \
        "$cases" "$start" "$end" "$size"
done
echo "series table: $(stat -c %s "$out/run/series/data.parquet") bytes; $(nproc) cores, $(uname -m)"
