#!/usr/bin/env bash
# What the test suites install, in one place:
#
#   scripts/test-deps.sh python                 the venv target/py-venv with the Python
#                                               suite's requirements from PyPI
#   scripts/test-deps.sh debian CMD=PACKAGE...  each Debian PACKAGE whose command CMD is
#                                               missing (CMD may list alternatives: a|b)
#
# Each suite in scripts/tests.d/ calls it for what it needs. scripts/test-all.sh also
# starts it in the background before `cargo test`, so that the downloads (network time:
# the Python requirements alone took 7 minutes from a slow registry) overlap the
# compiling (CPU time) instead of following it. A lock per kind makes a second caller wait
# for the first and then find everything installed: pip does not go to the network for a
# requirement already satisfied, and no package is installed twice.
#
# With TEST_DEPS_BACKGROUND=1 (test-all.sh's background run) sudo never asks for a
# password: it fails instead, and the suite's own call, in the foreground, asks.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
mkdir -p "$root/target"

kind="${1:-}"
shift || true
case "$kind" in
  python)
    exec 9>"$root/target/.test-deps-python.lock"
    flock 9
    venv="$root/target/py-venv"
    if [[ ! -x "$venv/bin/python" ]]; then
      echo "test-deps: creating $venv" >&2
      "${PYTHON:-python3}" -m venv "$venv"
    fi
    echo "test-deps: installing the Python suite's requirements" >&2
    # maturin builds the package; Pillow reads PNGs independently of the code under test;
    # Ray runs the distributed sweep.
    "$venv/bin/python" -m pip --disable-pip-version-check -q install \
      "maturin>=1.5,<2" "pytest>=7" "numpy>=1.21" "pandas>=1.3" "pyarrow>=8" "pillow>=9" "ray>=2.9"
    ;;
  debian)
    exec 9>"$root/target/.test-deps-debian.lock"
    flock 9
    missing=()
    for want in "$@"; do
      commands="${want%%=*}"
      package="${want#*=}"
      found=0
      IFS='|' read -ra alternatives <<<"$commands"
      for c in "${alternatives[@]}"; do
        command -v "$c" >/dev/null 2>&1 && found=1
      done
      ((found)) || missing+=("$package")
    done
    ((${#missing[@]})) || exit 0
    sudo=()
    if [[ "$(id -u)" -ne 0 ]]; then
      sudo=(sudo)
      [[ "${TEST_DEPS_BACKGROUND:-0}" == 1 ]] && sudo=(sudo -n)
    fi
    echo "test-deps: installing ${missing[*]}" >&2
    "${sudo[@]}" apt-get update -qq
    DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq "${missing[@]}" >/dev/null
    ;;
  *)
    echo "usage: scripts/test-deps.sh python | debian CMD=PACKAGE..." >&2
    exit 2
    ;;
esac
