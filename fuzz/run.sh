#!/usr/bin/env bash
# Runs every fuzz target for SECONDS each (default 180) on its corpus, kept in the repository
# (fuzz/corpus/<target>; new inputs are added to it). The test command runs `fuzz/run.sh 30 --ci`:
# new inputs go to a scratch directory (a run never changes the checkout), and the run is made
# deterministic, a fixed seed and 150,000 executions per target (about 10-30 s here) instead of a
# time limit, so that CI cannot fail on one machine's luck and pass on another's.
# A crash stops the script with libFuzzer's report and the input in fuzz/artifacts/<target>.
#
# No sanitizer (`-s none`): the code under test has no `unsafe` on x86-64 (the one block is the
# ARM square root, real.rs), so AddressSanitizer could only find what Rust's own checks already
# stop, at twice the build and run time. All targets are built in one cargo call (both cores),
# and in --ci mode they run two at a time.
set -euo pipefail
cd "$(dirname "$0")"
secs=${1:-180}
targets=(solve ransac calibrate rotation csv_reader)
rustup toolchain install nightly --profile minimal >/dev/null 2>&1 || rustup toolchain install nightly --profile minimal
command -v cargo-fuzz >/dev/null || cargo install cargo-fuzz --locked --version 0.13.2
cargo +nightly fuzz build -s none
bin=target/$(rustc +nightly -vV | sed -n 's/^host: //p')/release
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT

run() { # target: runs it, its log in $scratch/<target>.log, its verdict in $scratch/<target>.rc
    local t=$1 dirs limit
    if [ "${ci:-}" = 1 ]; then
        mkdir -p "$scratch/$t"
        dirs=("$scratch/$t" "corpus/$t")
        limit=(-seed=1 -runs=150000 -max_total_time="$((secs * 4))")
    else
        dirs=("corpus/$t")
        limit=(-max_total_time="$secs")
    fi
    mkdir -p "artifacts/$t"
    rc=0
    "$bin/$t" -artifact_prefix="artifacts/$t/" "${limit[@]}" -max_len=512 -rss_limit_mb=2048 \
        -print_final_stats=1 "${dirs[@]}" >"$scratch/$t.log" 2>&1 || rc=$?
    echo "$rc" >"$scratch/$t.rc"
}

report() { # target: prints its executions, or its report and fails
    local t=$1
    if [ "$(cat "$scratch/$t.rc")" != 0 ]; then
        tail -60 "$scratch/$t.log"
        echo "fuzz: $t failed"
        exit 1
    fi
    echo "fuzz: $t $(grep -E "^stat::number_of_executed_units" "$scratch/$t.log" || true)"
}

if [ "${2:-}" = "--ci" ]; then
    ci=1
    # Two at a time: the machine has two cores and each run is single-threaded.
    for ((i = 0; i < ${#targets[@]}; i += 2)); do
        run "${targets[i]}" &
        [ -z "${targets[i + 1]:-}" ] || run "${targets[i + 1]}" &
        wait
        report "${targets[i]}"
        [ -z "${targets[i + 1]:-}" ] || report "${targets[i + 1]}"
    done
else
    for t in "${targets[@]}"; do
        run "$t"
        report "$t"
    done
fi
