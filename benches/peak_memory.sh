#!/usr/bin/env bash
# Peak memory against study size: the default study cut to 0.2 s cases (0.1 s of record), once
# with 1,008 cases (56 seeds) and once with 10,008 (556 seeds), on the CPU backend. Each run
# records its peak resident memory (Linux VmHWM) in _manifest.json as peak_memory_bytes; a run
# that streams its results holds the same memory whatever its number of cases.
#
#   bash benches/peak_memory.sh            # builds the release binary first
#   THREADS=1 bash benches/peak_memory.sh
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-/tmp}"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
threads="${THREADS:-$(nproc)}"
for seeds in 56 556; do
    ./target/release/drivelanes run --backend cpu --threads "$threads" -q \
        --out "$out/s$seeds" \
        --set study.duration_s=0.2 --set study.transient_s=0.1 --set "matrix.seeds=$seeds" \
        > /dev/null
done
python3 - "$out/s56/_manifest.json" "$out/s556/_manifest.json" "$threads" <<'PY'
import json, platform, sys
runs = [json.load(open(p)) for p in sys.argv[1:3]]
for m in runs:
    print(f"{m['cases']['total']:6d} cases: peak {m['peak_memory_bytes'] / 2**20:6.1f} MiB, {m['wall_s']:5.1f} s")
ratio = runs[1]["peak_memory_bytes"] / runs[0]["peak_memory_bytes"]
print(f"ratio {ratio:.3f} (threads {sys.argv[3]}, {platform.machine()})")
PY
