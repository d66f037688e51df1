#!/usr/bin/env bash
# The solver's cost against train length (issue 7): runs the `stop` scenario (full service at 5 s,
# 150 s simulated) of the ECP train at 25, 75, 150 and 300 cars and of the conventional 75-car
# train, one after another, and prints a markdown table from each run's summary.json.
#
#   scripts/scaling.sh                          # build release once, then all five models
#   scripts/scaling.sh models/train_25_ecp.yaml models/train_75_ecp.yaml   # only these
#   CONSIST=/tmp/consist_baseline scripts/scaling.sh                       # another binary, no build
#
# CONSIST: the binary (default target/release/consist, built here by `cargo build --release`;
# when CONSIST is given, nothing is built). OUT: where the runs are written (default out/scaling,
# one directory per model). SCENARIO: default stop. The runs' own messages go to stderr, the
# table to stdout. Needs python3 to read the JSON.
set -euo pipefail
cd "$(dirname "$0")/.."

models=("$@")
if [ ${#models[@]} -eq 0 ]; then
    models=(models/train_25_ecp.yaml models/train_75_ecp.yaml models/train_150_ecp.yaml models/train_300_ecp.yaml
        models/train_75_conventional.yaml)
fi
scenario=${SCENARIO:-stop}
out=${OUT:-out/scaling}

if [ -z "${CONSIST:-}" ]; then
    cargo build --release >&2
fi
CONSIST=${CONSIST:-target/release/consist}

summaries=()
for m in "${models[@]}"; do
    dir="$out/$(basename "$m" .yaml)"
    "$CONSIST" run "$m" --scenario "$scenario" --out "$dir" >&2
    summaries+=("$dir/summary.json")
done

echo "\`CONSIST=$CONSIST OUT=$out SCENARIO=$scenario $0 $*\`"
echo
echo "binary \`$CONSIST\`; source tree $(git describe --always --dirty 2>/dev/null || echo '(no git)'); $(date -u '+%Y-%m-%d %H:%M UTC'); $(nproc) cores"
echo
python3 - "${summaries[@]}" <<'EOF'
import json, sys

print("| train | states | steps | rhs evaluations | bodies' substeps / their evaluations (+ by segments) | bodies evaluated in them | Jacobians (whole + bodies' columns) | Newton rejections | error rejections | wall time [s] | real-time factor | ms per step |")
print("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
for path in sys.argv[1:]:
    s = json.load(open(path))
    st = s["solver"]
    print(
        f"| {s['model']} | {s['n_states']} | {s['steps']} | {st['rhs_evaluations']} "
        f"| {st.get('window_substeps', 0)} / {st.get('window_evaluations', 0)} (+ {st.get('window_partial_evaluations', 0)}) | {st.get('window_body_evaluations', 0)} | {st['jacobians']} + {st.get('motion_jacobians', 0)} "
        f"| {st['rejected_newton']} | {st['rejected_error']} | {s['wall_time_s']:.2f} "
        f"| {s['real_time_factor']:.1f} | {1000 * s['wall_time_s'] / max(s['steps'], 1):.2f} |"
    )
EOF
