#!/usr/bin/env bash
# Runs every fuzz target for SECONDS each (default 180) on its corpus, kept in the repository
# (fuzz/corpus/<target>; new inputs are added to it). The test command runs `fuzz/run.sh 30 --ci`,
# which writes new inputs to a scratch directory instead, so a run never changes the checkout.
# A crash stops the script with libFuzzer's report and the input in fuzz/artifacts/<target>.
set -euo pipefail
cd "$(dirname "$0")"
secs=${1:-180}
rustup toolchain install nightly --profile minimal >/dev/null 2>&1 || rustup toolchain install nightly --profile minimal
command -v cargo-fuzz >/dev/null || cargo install cargo-fuzz --locked --version 0.13.2
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
for t in solve ransac calibrate rotation csv_reader; do
    echo "fuzz: $t for ${secs}s"
    if [ "${2:-}" = "--ci" ]; then
        mkdir -p "$scratch/$t"
        dirs=("$scratch/$t" "corpus/$t")
    else
        dirs=("corpus/$t")
    fi
    if ! cargo +nightly fuzz run "$t" "${dirs[@]}" -- -max_total_time="$secs" -max_len=512 \
        -rss_limit_mb=2048 -print_final_stats=1 >"$scratch/$t.log" 2>&1; then
        tail -60 "$scratch/$t.log"
        echo "fuzz: $t failed"
        exit 1
    fi
    grep -E "^stat::number_of_executed_units" "$scratch/$t.log" || true
done
