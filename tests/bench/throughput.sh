#!/usr/bin/env bash
# Sweep throughput: the claims preset's `proposed` runs (SEEDS × 20 random starts, default
# 50 × 20 = 1000 runs of the 50 s default scenario) on 1 thread and on THREADS threads (default:
# every core), timed whole. Prints the single-run speed, runs/s on each thread count and the
# parallel efficiency = runs/s on N threads / (N × runs/s on 1 thread), and checks that both
# sweeps wrote the same rows (wall times aside). Run it on a quiet machine: other jobs on the
# cores show up as lost efficiency.
#
#   tests/bench/throughput.sh                 # 1000 runs, twice (≈ 4 min on 2 idle cores)
#   SEEDS=5 tests/bench/throughput.sh         # 100 runs, twice
#   BIN=path/to/safe-lirl THREADS=16 tests/bench/throughput.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=${BIN:-target/release/safe-lirl}
SEEDS=${SEEDS:-50}
THREADS=${THREADS:-$(nproc)}
if [[ ! -x $BIN ]]; then
    cargo build --release --locked --bin safe-lirl
fi
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

# Wall seconds of one sweep on $1 threads into $out/t$1.
sweep() {
    local start end
    start=$(date +%s.%N)
    "$BIN" sweep --preset claims --controllers proposed --seeds "$SEEDS" \
        --threads "$1" --out "$out/t$1" --quiet
    end=$(date +%s.%N)
    awk -v a="$start" -v b="$end" 'BEGIN { printf "%.3f", b - a }'
}

# The rows without their wall-time column.
rows() {
    awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "wall_s") c = i }
             { $c = ""; print }' OFS=, "$1/runs.csv"
}

w1=$(sweep 1)
wn=$(sweep "$THREADS")
n=$(($(wc -l <"$out/t1/runs.csv") - 1))
if ! cmp -s <(rows "$out/t1") <(rows "$out/t$THREADS"); then
    echo "throughput: the rows on 1 and $THREADS threads differ" >&2
    exit 1
fi
# Single-run speed: the mean of the rows' own wall times on 1 thread.
mean=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "wall_s") c = i; next }
                { s += $c } END { printf "%.4f", s / (NR - 1) }' "$out/t1/runs.csv")
awk -v n="$n" -v w1="$w1" -v wn="$wn" -v t="$THREADS" -v mean="$mean" -v load="$(cut -d' ' -f1-3 /proc/loadavg)" 'BEGIN {
    r1 = n / w1; rn = n / wn
    printf "runs: %d proposed (50 s each), load average at the end: %s\n", n, load
    printf "single run: %.3f s (mean of the 1-thread rows), %.0f× real time\n", mean, 50 / mean
    printf "1 thread:  %7.1f s wall, %6.2f runs/s\n", w1, r1
    printf "%d threads: %7.1f s wall, %6.2f runs/s\n", t, wn, rn
    printf "parallel efficiency on %d threads: %.1f %%\n", t, 100 * rn / (t * r1)
}'
