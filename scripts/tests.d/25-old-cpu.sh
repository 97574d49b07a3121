#!/usr/bin/env bash
# On a CPU older than the x86-64-v3 build (texfilter::cpu), under QEMU's user-mode
# emulation of a Westmere (SSE4.2, no AVX): the command line must stop at start-up with
# the message that says how to build for any x86-64 and exit 1, not die of SIGILL, and the
# Python module must raise ImportError with that message; on an emulated Haswell (all of
# x86-64-v3) both must run. Installs qemu-user with apt-get when missing. A few seconds.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
cd "$root"
if [[ "$(uname -m)" != "x86_64" ]]; then
  echo "25-old-cpu: not an x86-64 machine; nothing to check" >&2
  exit 0
fi
if ! command -v qemu-x86_64 >/dev/null 2>&1; then
  sudo=()
  [[ "$(id -u)" -ne 0 ]] && sudo=(sudo)
  echo "25-old-cpu: installing qemu-user" >&2
  "${sudo[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq qemu-user >/dev/null
fi
# The binary `cargo test --workspace` built (see 30-browser.sh).
cargo test --workspace --no-run --quiet
bin="$root/target/debug/texfilter"
expect="rebuild it for any x86-64 CPU with RUSTFLAGS"
failed=0

set +e
out="$(qemu-x86_64 -cpu Westmere "$bin" --version 2>&1)"
rc=$?
set -e
if [[ $rc -eq 1 && "$out" == *"$expect"* ]]; then
  echo "ok     the command line on a Westmere: exit 1 with the message" >&2
else
  echo "FAILED the command line on a Westmere: exit $rc, output: $out" >&2
  failed=1
fi
if qemu-x86_64 -cpu Haswell "$bin" --version 2>/dev/null | grep -q "^texfilter "; then
  echo "ok     the command line on a Haswell: runs" >&2
else
  echo "FAILED the command line on a Haswell does not run" >&2
  failed=1
fi

py="$root/target/py-venv/bin/python"
if [[ -x "$py" ]] && "$py" -c "import texfilter" 2>/dev/null; then
  check='
import sys
try:
    import texfilter
except ImportError as e:
    sys.exit(0 if "rebuild it for any x86-64" in str(e) else 3)
sys.exit(0 if sys.argv[1] == "Haswell" else 4)
'
  for cpu in Westmere Haswell; do
    set +e
    qemu-x86_64 -cpu "$cpu" "$py" -c "$check" "$cpu" 2>/dev/null
    rc=$?
    set -e
    if [[ $rc -eq 0 ]]; then
      echo "ok     the Python module on a $cpu" >&2
    else
      echo "FAILED the Python module on a $cpu (exit $rc)" >&2
      failed=1
    fi
  done
else
  echo "25-old-cpu: no Python venv with texfilter (20-python.sh makes it); its check skipped" >&2
fi
exit $failed
