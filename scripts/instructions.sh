#!/usr/bin/env bash
# The 300-car against the 75-car ECP stop counted in instructions, which this machine's drift
# does not move (issue 7; wall times here vary by ±30 % within an hour, README "Measuring
# performance"). Runs criterion's `train_75_ecp_stop_150s` and `train_300_ecp_stop_150s` from the
# `trains` bench binary under valgrind's callgrind, counting only inside `solver::simulate_into`
# (the integration and its in-memory recording, as the benchmark times it), and prints each
# run's instructions per call and the 300 / 75 ratio. Given BASELINE=<older bench binary>, it
# does the same for that one (both at once, one per core).
#
#   scripts/instructions.sh                     # build the bench binary, count its two stops
#   BASELINE=/tmp/base/trains-<hash> scripts/instructions.sh
#
# BENCH: the bench binary (default: built here by `cargo bench --bench trains --no-run`). About
# 7 minutes (callgrind runs some 50 times slower). Instructions are not time: the 300-car train's
# larger working set costs it more cache misses per instruction, so its wall-time ratio runs
# above this one. Needs valgrind and python3.
set -euo pipefail
cd "$(dirname "$0")/.."

command -v valgrind >/dev/null || { echo "instructions.sh: needs valgrind" >&2; exit 1; }
if [ -z "${BENCH:-}" ]; then
    BENCH=$(cargo bench --bench trains --no-run 2>&1 | sed -n 's/.*Executable benches\/trains.rs (\(.*\))/\1/p' | tail -1)
    [ -n "$BENCH" ] || { echo "instructions.sh: could not build or find the trains bench binary" >&2; exit 1; }
fi
bins=("$(realpath "$BENCH")")
if [ -n "${BASELINE:-}" ]; then
    bins+=("$(realpath "$BASELINE")")
fi

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# One binary's two stops, one after the other: "<binary> <benchmark> <instructions> <calls>".
count() {
    local bin=$1 k=$2
    for name in train_75_ecp_stop_150s train_300_ecp_stop_150s; do
        local dir="$work/$k.$name"
        mkdir -p "$dir"
        (cd "$dir" && valgrind --tool=callgrind --callgrind-out-file="$dir/cg.out.%p" \
            --toggle-collect='consist::solver::simulate_into*' \
            "$bin" --bench --profile-time 1 "$name" >/dev/null 2>"$dir/log")
        local total calls
        total=$(cat "$dir"/cg.out.* | sed -n 's/^totals: //p' | awk '{s += $1} END {printf "%.0f\n", s}')
        # How many times simulate was called (criterion's profile mode: once, each call taking
        # longer than the second asked for under callgrind).
        calls=$(for f in "$dir"/cg.out.*; do callgrind_annotate --inclusive=yes --tree=caller "$f" 2>/dev/null; done |
            sed -n 's/.*< .*consist::solver::simulate (\([0-9]*\)x).*/\1/p' | awk '{s += $1} END {printf "%.0f\n", s}')
        echo "$bin $name $total $calls"
    done
}

k=0
for b in "${bins[@]}"; do
    count "$b" "$k" >"$work/counts.$k" &
    k=$((k + 1))
done
wait
cat "$work"/counts.* | python3 -c '
import sys, collections
rows = collections.defaultdict(dict)
for line in sys.stdin:
    b, name, total, calls = line.split()
    rows[b][name] = float(total) / max(float(calls), 1.0)
for b, r in rows.items():
    a, c = r["train_75_ecp_stop_150s"], r["train_300_ecp_stop_150s"]
    print(f"`{b}`: 75 cars {a / 1e9:.3f} G instructions, 300 cars {c / 1e9:.3f} G; 300 / 75 = {c / a:.3f} (target 4.5 in wall time)")
'
