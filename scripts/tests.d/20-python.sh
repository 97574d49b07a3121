#!/usr/bin/env bash
# The Python package (python/, crates/texfilter-py): a venv under target/py-venv with what
# the tests need (scripts/test-deps.sh python: maturin, pytest, numpy, pandas, pyarrow,
# Pillow to read PNGs independently, Ray for the distributed sweep), the package installed
# by the README's command (`pip install ./python`, here without build isolation so it uses
# the venv's maturin and needs no second download), the CLI that the renders are held
# against bit for bit (the one `cargo test --workspace` builds: test-all.sh has built it
# already, so this costs nothing there), then pytest.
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
# The release build, in 256 codegen units (incremental) rather than 16, as the test
# profile's library: the same results (the tests check them; the code may run a little
# slower, and nothing here times it), built faster on two cores (the library alone in the
# test profile: 186 s against 219 s in 16 units). This was the test run's longest step:
# 381 s of a fresh clone's run at e80874d; the whole Python suite took 392 s after it.
CARGO_PROFILE_RELEASE_INCREMENTAL=true \
  "${pip[@]}" install --no-build-isolation --force-reinstall --no-deps ./python

echo "20-python: building the CLI the tests compare with (cargo test --workspace --no-run)" >&2
cargo test --workspace --no-run -q

echo "20-python: pytest" >&2
# From the repository root, so `import texfilter` finds the installed package, not the
# sources in python/texfilter (which lack the native module).
TEXFILTER_CLI="$root/target/debug/texfilter" \
  "$venv/bin/python" -m pytest -q -p no:cacheprovider python/tests "$@"
