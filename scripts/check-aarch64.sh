#!/usr/bin/env bash
# The core library on aarch64 (NEON, the `wide` crate's and the scalar paths; no x86
# dispatch): cross-compiles its tests for aarch64-unknown-linux-gnu and runs them under
# QEMU's user-mode emulation. Not part of scripts/test-all.sh: it needs the Rust standard
# library for aarch64 from rustup's server (`rustup target add`), which is not one of the
# registries CI is guaranteed to reach. Installs Debian's gcc-aarch64-linux-gnu,
# libc6-dev-arm64-cross and qemu-user when missing. About 10 minutes on 2 cores.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"
target=aarch64-unknown-linux-gnu
packages=(gcc-aarch64-linux-gnu libc6-dev-arm64-cross qemu-user)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  sudo=()
  [[ "$(id -u)" -ne 0 ]] && sudo=(sudo)
  echo "check-aarch64: installing ${missing[*]}" >&2
  "${sudo[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq "${missing[@]}" >/dev/null
fi
rustup target list --installed | grep -qx "$target" || rustup target add "$target"
# Optimization level 1: the emulated tests still run in a minute or two, and the build is
# minutes shorter than at level 3.
CARGO_TARGET_DIR="$root/target/aarch64" \
  CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_LINKER=aarch64-linux-gnu-gcc \
  CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_RUNNER="qemu-aarch64 -L /usr/aarch64-linux-gnu" \
  cargo test -p texfilter --lib --target "$target" \
  --config 'profile.dev.package."*".opt-level=1' --config 'profile.dev.opt-level=1'
