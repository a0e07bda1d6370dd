#!/usr/bin/env bash
# Rewrites docs/architecture.md from `cargo metadata` (the crate graph and each crate's
# description); tests/architecture.rs checks that it is current.
set -euo pipefail
cd "$(dirname "$0")/.."
HOCKEY_WRITE_ARCHITECTURE=1 cargo test --offline --test architecture -- --quiet
echo "wrote docs/architecture.md"
