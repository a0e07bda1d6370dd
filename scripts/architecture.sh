#!/usr/bin/env bash
# Rewrites docs/architecture.md from `cargo metadata` (the crate graph and each crate's
# description) and the fixed section on the node template; tests/architecture.rs renders it
# and checks that it is current.
set -euo pipefail
cd "$(dirname "$0")/.."
HOCKEY_WRITE_ARCHITECTURE=1 cargo test --offline --test architecture -- --quiet
echo "wrote docs/architecture.md"
