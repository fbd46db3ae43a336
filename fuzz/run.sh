#!/usr/bin/env bash
# Runs every fuzz target for SECONDS each (default 180) on its corpus, kept in the repository
# (fuzz/corpus/<target>; new inputs are added to it). The test command runs `fuzz/run.sh 30 --ci`:
# new inputs go to a scratch directory (a run never changes the checkout), and the run is made
# deterministic, a fixed seed and 150,000 executions per target (about 10-30 s here) instead of a
# time limit, so that CI cannot fail on one machine's luck and pass on another's.
# A crash stops the script with libFuzzer's report and the input in fuzz/artifacts/<target>.
set -euo pipefail
cd "$(dirname "$0")"
secs=${1:-180}
rustup toolchain install nightly --profile minimal >/dev/null 2>&1 || rustup toolchain install nightly --profile minimal
command -v cargo-fuzz >/dev/null || cargo install cargo-fuzz --locked --version 0.13.2
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
for t in solve ransac calibrate rotation csv_reader; do
    echo "fuzz: $t"
    if [ "${2:-}" = "--ci" ]; then
        mkdir -p "$scratch/$t"
        dirs=("$scratch/$t" "corpus/$t")
        limit=(-seed=1 -runs=150000 -max_total_time="$((secs * 4))")
    else
        dirs=("corpus/$t")
        limit=(-max_total_time="$secs")
    fi
    if ! cargo +nightly fuzz run "$t" "${dirs[@]}" -- "${limit[@]}" -max_len=512 \
        -rss_limit_mb=2048 -print_final_stats=1 >"$scratch/$t.log" 2>&1; then
        tail -60 "$scratch/$t.log"
        echo "fuzz: $t failed"
        exit 1
    fi
    grep -E "^stat::number_of_executed_units" "$scratch/$t.log" || true
done
