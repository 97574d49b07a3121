#!/usr/bin/env bash
# The explorer (`texfilter serve`) in a real browser: Debian's chromium driven through
# chromium-driver (WebDriver) by scripts/browser/explorer_test.py, which starts the server
# on a free loopback port, clicks, drags, types and uploads as a user would, and reads the
# pixels on screen. Installs chromium and chromium-driver with apt-get when missing.
# Screenshots: target/browser-screenshots/ (git-ignored). About a minute once built.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
cd "$root"

"$root/scripts/test-deps.sh" debian 'chromium|chromium-browser=chromium' chromedriver=chromium-driver
command -v python3 >/dev/null 2>&1 || { echo "30-browser: python3 is needed" >&2; exit 1; }

# The binary `cargo test --workspace` builds for the CLI's own tests (the test profile
# optimizes, see Cargo.toml): after test-all.sh's `cargo test --workspace` this is already
# done. (`-p texfilter-cli` alone would unify features differently and rebuild everything.)
# Nothing here is timed (bench/serve/ is, with --release).
cargo test --workspace --no-run --quiet
timeout 900 python3 scripts/browser/explorer_test.py "$root/target/debug/texfilter"
