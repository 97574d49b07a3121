#!/usr/bin/env bash
# The explorer (`texfilter serve`) in a real browser: Debian's chromium driven through
# chromium-driver (WebDriver) by scripts/browser/explorer_test.py, which starts the server
# on a free loopback port, clicks, drags, types and uploads as a user would, and reads the
# pixels on screen. Installs chromium and chromium-driver with apt-get when missing.
# Screenshots: target/browser-screenshots/ (git-ignored). About a minute once built.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
cd "$root"

missing=()
command -v chromium >/dev/null 2>&1 || command -v chromium-browser >/dev/null 2>&1 || missing+=(chromium)
command -v chromedriver >/dev/null 2>&1 || missing+=(chromium-driver)
if ((${#missing[@]})); then
  sudo=()
  [[ "$(id -u)" -ne 0 ]] && sudo=(sudo)
  echo "30-browser: installing ${missing[*]}" >&2
  "${sudo[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq "${missing[@]}" >/dev/null
fi
command -v python3 >/dev/null 2>&1 || { echo "30-browser: python3 is needed" >&2; exit 1; }

# The binary `cargo test --workspace` builds for the CLI's own tests (the test profile
# optimizes, see Cargo.toml): after test-all.sh's `cargo test --workspace` this is already
# done. (`-p texfilter-cli` alone would unify features differently and rebuild everything.)
# Nothing here is timed (bench/serve/ is, with --release).
cargo test --workspace --no-run --quiet
timeout 900 python3 scripts/browser/explorer_test.py "$root/target/debug/texfilter"
