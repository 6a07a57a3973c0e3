#!/usr/bin/env bash
# The CPU kernel against an earlier commit's, in one run: builds the `lanes` benchmark of REV in
# a git worktree beside this checkout (its own target folder), then runs the two benchmarks in
# alternation, ROUNDS times each, and prints each one's best and median throughput. A shared
# virtual machine drifts by tens of percent within minutes, so only figures taken in
# alternation are compared; the best of the rounds is the least disturbed.
#
#   bash benches/lanes_before_after.sh 800640d            # DT1, 5 rounds
#   FILTER='cpu_DT2/' ROUNDS=3 THREADS=1 bash benches/lanes_before_after.sh 800640d
set -euo pipefail
cd "$(dirname "$0")/.."
rev="${1:?usage: lanes_before_after.sh REV}"
filter="${FILTER:-cpu_DT1/}"
rounds="${ROUNDS:-5}"
here="$(pwd)"
base="$here/target/before-after/$rev"
if [ ! -d "$base/src" ]; then
    git worktree add --force --detach "$base" "$rev" > /dev/null
fi
# The recorded commit 800640d indexed its cases as a list in this benchmark; later commits
# read them through CaseSet::get, which is what the kernel comparison needs.
sed -i 's/let case = prep.cases\[0\].clone();/let case = prep.cases.get(0);/' "$base/benches/lanes.rs"
bench_binary() {
    (cd "$1" && CARGO_TARGET_DIR="$2" cargo bench --bench lanes --no-run --message-format=json 2> /dev/null) |
        python3 -c 'import json,sys
for l in sys.stdin:
    m = json.loads(l)
    if m.get("reason") == "compiler-artifact" and m["target"]["name"] == "lanes" and m.get("executable"):
        print(m["executable"])'
}
before="$(bench_binary "$base" "$here/target/before-after/target")"
after="$(bench_binary "$here" "$here/target")"
raw="$(mktemp)"
trap 'rm -f "$raw"' EXIT
threads=()
if [ -n "${THREADS:-}" ]; then threads=(env "RAYON_NUM_THREADS=$THREADS"); fi
for _ in $(seq "$rounds"); do
    for which in before after; do
        if [ "$which" = before ]; then bin="$before" dir="$base"; else bin="$after" dir="$here"; fi
        (cd "$dir" && "${threads[@]}" "$bin" --bench "$filter" --measurement-time 3 --warm-up-time 1 --noplot 2>&1) |
            awk -v w="$which" '/^cpu_/{name=$1} /thrpt:/ && !/%/{print w, name, $4 * ($5 == "Melem/s" ? 1e6 : 1e3)}' >> "$raw"
    done
done
python3 - "$raw" "$rev" <<'PY'
import collections, platform, statistics, sys
runs = collections.defaultdict(list)
for line in open(sys.argv[1]):
    which, name, rate = line.split()
    runs[(name, which)].append(float(rate))
cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), platform.machine())
print(f"lane-steps/s, {cpu}; before = {sys.argv[2]}")
for name in sorted({n for n, _ in runs}):
    b, a = runs[(name, "before")], runs[(name, "after")]
    print(f"{name:24s} before best {max(b):.3g} median {statistics.median(b):.3g}   "
          f"after best {max(a):.3g} median {statistics.median(a):.3g}   "
          f"ratio best {max(a) / max(b):.2f} median {statistics.median(a) / statistics.median(b):.2f}")
PY
