#!/usr/bin/env bash
# Every test posekit has, starting from a fresh machine (README's second command; .ci/run
# calls it). It installs what it needs itself.
set -euo pipefail
cd "$(dirname "$0")/.."

step() { printf '\n==> %s\n' "$*"; }
start=$(date +%s)

step "toolchain: rustfmt, clippy and the Cortex-M4F target"
rustup component add rustfmt clippy
rustup target add thumbv7em-none-eabihf

step "cargo fmt --check"
cargo fmt --all -- --check

step "cargo clippy (every target, every feature, warnings are errors)"
cargo clippy --workspace --all-targets --all-features -- -D warnings

step "pose-core for thumbv7em-none-eabihf, no default features (no std, no allocator)"
cargo build -p pose-core --no-default-features --target thumbv7em-none-eabihf
cargo build -p pose-core --no-default-features --features glam --target thumbv7em-none-eabihf

step "a three-line no_std consumer crate for thumbv7em-none-eabihf"
cargo build --manifest-path ci/nostd-consumer/Cargo.toml --target thumbv7em-none-eabihf \
    --target-dir target/nostd-consumer

step "tests: pose-core with no features (the firmware configuration)"
cargo test -p pose-core

step "tests: the whole workspace with every feature (unit, integration, doc tests)"
cargo test --workspace --all-features

step "Python: a fresh .venv, the posekit wheel (maturin), pytest against OpenCV, scipy, real data"
source scripts/python_env.sh
python -m pytest -q crates/pose-py/tests

step "the main job (README's first command)"
cargo run --release -p pose-cli -- demo >/dev/null
cargo run --release --example demo >/dev/null

printf '\nall tests passed in %ss\n' "$(($(date +%s) - start))"
