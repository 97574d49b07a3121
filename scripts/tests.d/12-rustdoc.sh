#!/usr/bin/env bash
# The documentation builds without a warning. The library, with every feature on: once as
# a user reads it (public items only, where a link from a public item to a private one is
# an error), once with the private items (rustdoc drops private items before it resolves
# links, so only this run checks the links in the crate-private code most of the
# pipeline's docs live in). The command line and the Python binding, which have no public
# API to read, with their private items. The doc tests themselves run in
# `cargo test --workspace`.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
cd "$root"
export RUSTDOCFLAGS="-D warnings"
cargo doc -p texfilter --no-deps --all-features
cargo doc -p texfilter --no-deps --all-features --document-private-items
cargo doc -p texfilter-cli -p texfilter-py --no-deps --document-private-items
