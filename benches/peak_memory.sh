#!/usr/bin/env bash
# Peak memory against study size: the default study cut to 0.04 s cases (0.02 s of record) on
# the CPU backend, at 1,008, 10,008 and 100,008 cases (56, 556 and 5,556 seeds); SEEDS=... picks
# others (55556 gives 1,000,008 cases, about 25 minutes on 2 cores). Each run records its peak
# resident memory (Linux VmHWM) in _manifest.json as peak_memory_bytes. The cases are enumerated
# from their index and every table streams, so what grows with the study is only the lifetime's
# per-seed values (24 bytes a seed, component and design, the data of lifetime_seeds).
#
#   bash benches/peak_memory.sh            # builds the release binary first
#   THREADS=1 SEEDS="56 556" bash benches/peak_memory.sh
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-/tmp}"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
threads="${THREADS:-$(nproc)}"
manifests=()
for seeds in ${SEEDS:-56 556 5556}; do
    ./target/release/drivelanes run --backend cpu --threads "$threads" -q \
        --out "$out/s$seeds" \
        --set study.duration_s=0.04 --set study.transient_s=0.02 --set "matrix.seeds=$seeds" \
        > /dev/null
    manifests+=("$out/s$seeds/_manifest.json")
done
python3 - "$threads" "${manifests[@]}" <<'PY'
import json, platform, sys
runs = [json.load(open(p)) for p in sys.argv[2:]]
first = runs[0]["peak_memory_bytes"]
for m in runs:
    peak = m["peak_memory_bytes"]
    print(f"{m['cases']['total']:8d} cases: peak {peak / 2**20:6.1f} MiB ({peak / first:.3f} x the first), {m['wall_s']:7.1f} s")
print(f"threads {sys.argv[1]}, {platform.machine()}")
PY
