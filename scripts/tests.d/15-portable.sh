#!/usr/bin/env bash
# The portable build: the core library's tests compiled for any x86-64 CPU
# (-C target-cpu=x86-64: SSE2, no AVX2 or FMA), so the paths that a CPU without AVX2 runs,
# the scalar twins of every SIMD path, are tested as well as the x86-64-v3 build's
# (.cargo/config.toml) that `cargo test --workspace` tests. Its own target directory, so
# the two builds do not invalidate each other.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
cd "$root"
if [[ "$(uname -m)" != "x86_64" ]]; then
  echo "15-portable: not an x86-64 machine; the default build is already portable here" >&2
  exit 0
fi
# Optimization level 1 for this build and its dependencies: it compiles in about 3.5
# minutes on 2 cores instead of about 5, and its 80-odd tests still run in seconds.
CARGO_TARGET_DIR="$root/target/portable" RUSTFLAGS="-C target-cpu=x86-64" \
  cargo test -p texfilter --lib \
  --config 'profile.dev.package."*".opt-level=1' --config 'profile.test.opt-level=1'
