#!/usr/bin/env bash
# The CPU kernel against an earlier commit's, in one run: builds the `lanes` benchmark of REV in
# a git worktree beside this checkout (its own target folder), then runs the two benchmarks in
# alternation, ROUNDS times each, and prints each one's best and median throughput. A shared
# virtual machine drifts by tens of percent within minutes, so only figures taken in
# alternation are compared; the best of the rounds is the least disturbed. It also pools every
# sample criterion took (each a timed run of several iterations) over the rounds and prints the
# rate that the fastest 10 % and 25 % of them reach: where neighbours slow the machine for
# seconds at a time, those quantiles move least between calls.
#
#   bash benches/lanes_before_after.sh 800640d            # DT1, 5 rounds
#   FILTER='cpu_DT2/' ROUNDS=3 THREADS=1 bash benches/lanes_before_after.sh 800640d
#   ROUNDS=30 MEASURE_S=1 bash benches/lanes_before_after.sh a40af6b  # many short pairs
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
samples="$(mktemp)"
home="$(mktemp -d)"
trap 'rm -rf "$raw" "$samples" "$home"' EXIT
threads=()
if [ -n "${THREADS:-}" ]; then threads=(env "RAYON_NUM_THREADS=$THREADS"); fi
for _ in $(seq "$rounds"); do
    for which in before after; do
        if [ "$which" = before ]; then bin="$before" dir="$base"; else bin="$after" dir="$here"; fi
        rm -rf "$home"/*
        (cd "$dir" && CRITERION_HOME="$home" "${threads[@]}" "$bin" --bench "$filter" --measurement-time "${MEASURE_S:-3}" --warm-up-time 1 --noplot 2>&1) |
            awk -v w="$which" '/^cpu_/{name=$1} /thrpt:/ && !/%/{print w, name, $4 * ($5 == "Melem/s" ? 1e6 : 1e3)}' >> "$raw"
        python3 - "$home" "$which" >> "$samples" <<'PY'
import json, pathlib, sys
for b in pathlib.Path(sys.argv[1]).rglob("new/benchmark.json"):
    meta, s = json.loads(b.read_text()), json.loads((b.parent / "sample.json").read_text())
    for t, n in zip(s["times"], s["iters"]):
        print(sys.argv[2], meta["full_id"], meta["throughput"]["Elements"] / (t / n) * 1e9)
PY
    done
done
python3 - "$raw" "$rev" "$samples" <<'PY'
import collections, math, platform, statistics, sys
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
# Rounds pair a before and an after run taken seconds apart, so the machine's slow drift cancels
# in each round's ratio; the rounds' log ratios give a mean and a Student t interval.
T975 = [12.71, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
        2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
        2.052, 2.048, 2.045, 2.042]
print("paired rounds: the geometric mean of after / before, with its 95 % interval")
for name in sorted({n for n, _ in runs}):
    logs = [math.log(a / b) for b, a in zip(runs[(name, "before")], runs[(name, "after")])]
    mean = statistics.fmean(logs)
    if len(logs) > 1:
        half = T975[min(len(logs) - 2, len(T975) - 1)] * statistics.stdev(logs) / math.sqrt(len(logs))
        print(f"{name:24s} ratio {math.exp(mean):.3f}  95 % interval {math.exp(mean - half):.3f} to "
              f"{math.exp(mean + half):.3f}  ({len(logs)} rounds)")
pooled = collections.defaultdict(list)
for line in open(sys.argv[3]):
    which, name, rate = line.split()
    pooled[(name, which)].append(float(rate))
def fastest(v, share):
    v = sorted(v, reverse=True)
    return v[int(share * (len(v) - 1))]
print("criterion's samples pooled over the rounds: the rate the fastest 10 % / 25 % reach")
for name in sorted({n for n, _ in pooled}):
    b, a = pooled[(name, "before")], pooled[(name, "after")]
    q = [(fastest(b, s), fastest(a, s)) for s in (0.10, 0.25)]
    print(f"{name:24s} before {q[0][0]:.3g} / {q[1][0]:.3g}   after {q[0][1]:.3g} / {q[1][1]:.3g}   "
          f"ratio {q[0][1] / q[0][0]:.2f} / {q[1][1] / q[1][0]:.2f}   ({len(b)} and {len(a)} samples)")
PY
