#!/usr/bin/env bash
# The baseline code: the core library's tests again, with the run-time dispatch forced to
# the code every x86-64 CPU runs (TEXFILTER_DISPATCH=portable: SSE2, no AVX2 or FMA; see
# crates/texfilter/src/cpu.rs), so the scalar twins of every SIMD path are tested as well
# as the x86-64-v3 code that `cargo test --workspace` runs on this machine. The same test
# binary, so nothing is rebuilt: `--workspace` keeps the features `cargo test --workspace`
# built the library with (`-p texfilter` alone would build it again with its defaults).
# (tests/dispatch_cli.rs compares the two codes' renders.)
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
cd "$root"
TEXFILTER_DISPATCH=portable cargo test --workspace --lib
