#!/usr/bin/env bash
# The library's API documentation builds without a warning: every intra-doc link resolves
# (a link to a private item, or to one that a feature leaves out, is a warning), with
# every feature on, so the docs.rs-style build a user reads is the one checked. The doc
# tests themselves run in `cargo test --workspace`; this checks what they do not.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
cd "$root"
RUSTDOCFLAGS="-D warnings" cargo doc -p texfilter --no-deps --all-features
