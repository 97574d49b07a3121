#!/usr/bin/env bash
# The baseline code: the core library's tests again, with the run-time dispatch forced to
# the code every x86-64 CPU runs (TEXFILTER_DISPATCH=portable: SSE2, no AVX2 or FMA; see
# crates/texfilter/src/cpu.rs), so the scalar twins of every SIMD path are tested as well
# as the x86-64-v3 code that `cargo test --workspace` runs on this machine. The same test
# binaries, so nothing is rebuilt: `--workspace` keeps the features `cargo test --workspace`
# built the library with (`-p texfilter` alone would build it again with its defaults).
# The library's unit tests only: its integration tests would need a second build of the
# library (other features) and minutes more; the baseline tile loop is checked end to end
# by tests/dispatch_cli.rs (ten renders, both codes) and 25-old-cpu.sh (QEMU's Westmere).
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
cd "$root"
TEXFILTER_DISPATCH=portable cargo test --workspace --lib
