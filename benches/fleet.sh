#!/usr/bin/env bash
# `drivelanes fleet` at fleet scale: TURBINES (default 10,000) turbines, each a design and
# variant of the default study with hours in its three wind speeds over 1 to 5 years, rated
# against the default study's run. Prints the wall time and peak resident memory (GNU time), the
# rows written and the machine. The run is made once and kept in target/fleet-bench/run.
#
#   bash benches/fleet.sh                 # builds the release binary first
#   TURBINES=100000 bash benches/fleet.sh
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
work=target/fleet-bench
mkdir -p "$work"
if [ ! -f "$work/run/lifetime/data.parquet" ]; then
    rm -rf "$work/run"
    ./target/release/drivelanes run --out "$work/run" -q > /dev/null
fi
n="${TURBINES:-10000}"
# Deterministic hours from the turbine's number (no random generator, so every awk agrees).
awk -v n="$n" 'BEGIN {
    print "turbine,design,variant,wind_speed_mps,hours,years"
    split("LC0 LC1 LC2", d, " "); split("DT1 DT2", v, " "); split("8 11.4 16", w, " ")
    for (t = 1; t <= n; t++) {
        years = 1 + (t * 37) % 5
        for (b = 1; b <= 3; b++) {
            hours = years * (900 + (t * 7919 + b * 104729) % 2600)
            printf "T%05d,%s,%s,%s,%d,%d\n", t, d[1 + t % 3], v[1 + (t / 3) % 2], w[b], hours, years
        }
    }
}' > "$work/turbines.csv"
rm -rf "$work/out"
/usr/bin/time -v ./target/release/drivelanes fleet "$work/run" --turbines "$work/turbines.csv" \
    --out "$work/out" --top 3 2> "$work/time.txt"
grep -E "Elapsed \(wall|Maximum resident" "$work/time.txt"
echo "turbines file: $(($(wc -l < "$work/turbines.csv") - 1)) rows, $(du -h "$work/turbines.csv" | cut -f1)"
echo "machine: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(nproc) cores"
