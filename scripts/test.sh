#!/usr/bin/env bash
# Every test posekit has, starting from a fresh machine (README's second command; .ci/run
# calls it). It installs what it needs itself.
set -euo pipefail
cd "$(dirname "$0")/.."

start=$(date +%s)
last=$start
# Each step prints the time the previous one took, so that a slow CI run says where it went.
step() {
    now=$(date +%s)
    [ "$now" = "$start" ] || printf '    (%ss)\n' "$((now - last))"
    last=$now
    printf '\n==> [%ss] %s\n' "$((now - start))" "$*"
}

step "toolchain: rustfmt, clippy, llvm-tools and the ARM targets"
rustup component add rustfmt clippy llvm-tools
rustup target add thumbv7em-none-eabihf aarch64-unknown-linux-gnu aarch64-linux-android aarch64-apple-ios

step "Debian's cross tools: aarch64 linker and libc, qemu-user, qemu-system-arm"
need=()
command -v aarch64-linux-gnu-gcc >/dev/null || need+=(gcc-aarch64-linux-gnu)
[ -e /usr/aarch64-linux-gnu/lib/libc.so.6 ] || need+=(libc6-dev-arm64-cross)
command -v qemu-aarch64 >/dev/null || need+=(qemu-user)
command -v qemu-system-arm >/dev/null || need+=(qemu-system-arm)
if [ ${#need[@]} -gt 0 ]; then
    sudo=$([ "$(id -u)" = 0 ] || echo sudo)
    $sudo apt-get update -q
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends "${need[@]}"
fi

step "cargo fmt --check"
cargo fmt --all -- --check

step "cargo clippy (every target, every feature, warnings are errors)"
cargo clippy --workspace --all-targets --all-features -- -D warnings

step "cargo doc (the documentation builds without a warning: broken links are errors)"
RUSTDOCFLAGS="-D warnings" cargo doc --no-deps --workspace --all-features
./scripts/doc_examples.sh

step "pose-core for thumbv7em-none-eabihf, no default features (no std, no allocator)"
cargo build -p pose-core --no-default-features --target thumbv7em-none-eabihf
cargo build -p pose-core --no-default-features --features glam --target thumbv7em-none-eabihf

step "a three-line no_std consumer crate for thumbv7em-none-eabihf"
cargo build --manifest-path ci/nostd-consumer/Cargo.toml --target thumbv7em-none-eabihf \
    --target-dir target/nostd-consumer

step "tests: pose-core with no features (the firmware configuration)"
# The doc tests (358, each its own program: minutes to build) run once, in the workspace step.
cargo test -p pose-core --lib --tests

step "tests: pose-core's whole suite on aarch64 (phones), under qemu-aarch64 (.cargo/config.toml)"
# Unit and integration tests; not the doc tests (their examples run natively in the workspace
# step: 200 s of building here), nor SoftPOSIT's statistical runs (many random starts of the
# same generic code: 13 s natively, 140 s under the emulator).
cargo test -p pose-core --features alloc --target aarch64-unknown-linux-gnu --lib --tests -- --skip softposit_

step "pose-core as a library for Android and iOS (aarch64; a library build needs no linker)"
cargo build -p pose-core --features alloc --target aarch64-linux-android
cargo build -p pose-core --features alloc --target aarch64-apple-ios

step "Cortex-M4F firmware under qemu-system-arm (mps2-an386): the pipeline, the on-target tests"
(
    cd examples/firmware-m4
    cargo fmt -- --check
    cargo clippy --release --all-targets -- -D warnings
    cargo run --release --bin firmware
    cargo test --release
)
python3 scripts/arm_report.py --check

step "tests: the whole workspace with every feature (unit, integration, doc tests)"
cargo test --workspace --all-features

step "fuzzing: every target on its stored corpus, 150,000 seeded executions each (cargo-fuzz, nightly)"
./fuzz/run.sh 30 --ci

step "the main job (README's first command)"
cargo run --release -p pose-cli -- demo >/dev/null
cargo run --release --example demo >/dev/null

step "Python: a fresh .venv, the posekit wheel (maturin), pytest against OpenCV, scipy, real data; the faces' agreement"
source scripts/python_env.sh
# tests/test_agreement.py runs the CLI that the main job built.
POSEKIT_CLI="$PWD/target/release/pose" python -m pytest -q crates/pose-py/tests tests

step "the parametrization paper's three experiments, short run (BENCHMARKS.md has the full one)"
cargo run --release --example reproduce_paper -- --quick >/dev/null

printf '\nall tests passed in %ss\n' "$(($(date +%s) - start))"
