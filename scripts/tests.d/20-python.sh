#!/usr/bin/env bash
# The Python package (python/, crates/texfilter-py): a venv under target/py-venv with what
# the tests need (scripts/test-deps.sh python: maturin, pytest, numpy, pandas, pyarrow,
# Pillow to read PNGs independently, Ray for the distributed sweep), the package installed
# by the README's command (`pip install ./python`; here without build isolation, so it
# uses the venv's maturin and needs no second download, and in the dev profile), the CLI
# that the renders are held against bit for bit (the one `cargo test --workspace` builds:
# test-all.sh has built it already, so this costs nothing there), then pytest.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
cd "$root"

venv="$root/target/py-venv"
# The venv and the test requirements (test-all.sh may have started this in the background).
"$root/scripts/test-deps.sh" python
# maturin's build backend runs the `maturin` executable from PATH.
export PATH="$venv/bin:$PATH"
pip=("$venv/bin/python" -m pip --disable-pip-version-check -q)

echo "20-python: building and installing the package (pip install ./python)" >&2
# In the dev profile (MATURIN_PEP517_ARGS passes maturin's own flags through pip), which
# the test profile inherits unchanged (Cargo.toml), and with the features `cargo test
# --workspace` resolves (the pins in crates/texfilter-py/Cargo.toml, which
# scripts/check-feature-parity.sh checks): so maturin finds the library and its
# dependencies already built by test-all.sh's `cargo test` and compiles only the binding
# (10 to 25 s). The release build that `pip install ./python` makes for a user took 381 s
# of a quiet fresh clone's run (e80874d) and most of CI's Python suite. The dev profile is
# optimized like release (opt-level 3) and adds debug assertions and overflow checks: the
# same results, checked harder.
"$root/scripts/check-feature-parity.sh"
MATURIN_PEP517_ARGS="--profile dev" \
  "${pip[@]}" install --no-build-isolation --force-reinstall --no-deps ./python

echo "20-python: building the CLI the tests compare with (cargo test --workspace --no-run)" >&2
cargo test --workspace --no-run -q

echo "20-python: pytest" >&2
# From the repository root, so `import texfilter` finds the installed package, not the
# sources in python/texfilter (which lack the native module).
TEXFILTER_CLI="$root/target/debug/texfilter" \
  "$venv/bin/python" -m pytest -q -p no:cacheprovider python/tests "$@"
