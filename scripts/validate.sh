#!/usr/bin/env bash
# The long validation runs kept out of CI to hold it under 20 minutes: the
# tests marked #[ignore = "long validation ..."] (each one also prints its
# figures), run with the same build as the test suite. About 5 minutes on two
# cores after `bash scripts/test.sh`.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/env.sh
cargo test --workspace --locked -- --ignored --nocapture
