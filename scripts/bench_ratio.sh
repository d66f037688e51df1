#!/usr/bin/env bash
# The 300-car against the 75-car ECP stop (issue 7: at most 4.5 times the 75-car train's wall time
# per simulated second), in rounds: each round runs criterion's `train_75_ecp_stop_150s` and
# `train_300_ecp_stop_150s` (10 samples each) from the `trains` bench binary, and, when BASELINE
# names another such binary (built from an older commit, e.g. in a `git worktree`), that one
# right after, so both see the same hour of this machine. Prints per round the two medians and
# their ratio, then per binary the median of the rounds' ratios, the ratio of the medians and
# the ratio of the minima. The machine's speed drifts by ±15 % within minutes, so quote all
# three; a single round says little.
#
#   scripts/bench_ratio.sh                      # build the bench binary, 5 rounds
#   ROUNDS=10 BASELINE=/tmp/base_target/release/deps/trains-<hash> scripts/bench_ratio.sh
#
# ROUNDS: how many (default 5). BENCH: the bench binary (default: built here by
# `cargo bench --bench trains --no-run`). Needs python3.
set -euo pipefail
cd "$(dirname "$0")/.."

rounds=${ROUNDS:-5}
if [ -z "${BENCH:-}" ]; then
    BENCH=$(cargo bench --bench trains --no-run 2>&1 | sed -n 's/.*Executable benches\/trains.rs (\(.*\))/\1/p' | tail -1)
    [ -n "$BENCH" ] || { echo "bench_ratio.sh: could not build or find the trains bench binary" >&2; exit 1; }
fi
BENCH=$(realpath "$BENCH")
bins=("$BENCH")
if [ -n "${BASELINE:-}" ]; then
    bins+=("$(realpath "$BASELINE")")
fi

# Criterion writes its reports under the working directory: the runs go where they cannot clutter.
log=$(mktemp)
work=$(mktemp -d)
trap 'rm -rf "$log" "$work"' EXIT
for r in $(seq 1 "$rounds"); do
    for b in "${bins[@]}"; do
        (cd "$work" && "$b" --bench --noplot ecp_stop_150s 2>/dev/null) |
            grep -E "^trains/|time:" | paste - - |
            awk -v b="$b" -v r="$r" '{for (i = 1; i <= NF; i++) if ($i == "time:") print r, b, $1, $(i + 3), $(i + 4)}' |
            tee -a "$log" >&2
    done
done

python3 - "$log" <<'EOF'
import statistics, sys
runs = {}
for line in open(sys.argv[1]):
    r, b, name, value, unit = line.split()
    seconds = float(value) * {"ms": 1e-3, "s": 1.0, "µs": 1e-6}[unit]
    runs.setdefault(b, {}).setdefault(name.split("/")[-1], []).append(seconds)
for b, by_name in runs.items():
    short, long = by_name["train_75_ecp_stop_150s"], by_name["train_300_ecp_stop_150s"]
    ratios = [l / s for s, l in zip(short, long)]
    print(f"`{b}`, {len(ratios)} rounds")
    print(f"- 75 cars: {', '.join(f'{v:.3f}' for v in short)} s (median {statistics.median(short):.3f}, min {min(short):.3f})")
    print(f"- 300 cars: {', '.join(f'{v:.3f}' for v in long)} s (median {statistics.median(long):.3f}, min {min(long):.3f})")
    print(f"- 300 / 75 round by round: {', '.join(f'{v:.2f}' for v in ratios)}")
    print(f"- median of the rounds' ratios {statistics.median(ratios):.2f}; ratio of the medians "
          f"{statistics.median(long) / statistics.median(short):.2f}; ratio of the minima {min(long) / min(short):.2f} (target 4.5)")
EOF
