#!/usr/bin/env bash
# Every public item of pose-core has a runnable example. rustdoc's lint for it is
# nightly-only, so this uses a minimal nightly toolchain for the check alone; the build and the
# tests stay on stable.
set -euo pipefail
cd "$(dirname "$0")/.."
rustup toolchain install nightly --profile minimal >/dev/null 2>&1 || rustup toolchain install nightly --profile minimal
out=$(cargo +nightly rustdoc -p pose-core --all-features --target-dir target/nightly-doc -- \
    -Z unstable-options -Zcrate-attr="feature(rustdoc_missing_doc_code_examples)" \
    -W rustdoc::missing-doc-code-examples 2>&1)
# A nightly that renamed or dropped the lint must not pass silently.
if grep -q "unknown lint" <<<"$out"; then
    echo "$out"
    echo "this nightly does not know rustdoc::missing_doc_code_examples: update scripts/doc_examples.sh"
    exit 1
fi
missing=$(grep -c "missing code example" <<<"$out" || true)
if [ "$missing" != 0 ]; then
    grep -A3 "missing code example" <<<"$out"
    echo "pose-core: $missing public items without an example"
    exit 1
fi
echo "pose-core: every public item has an example"
