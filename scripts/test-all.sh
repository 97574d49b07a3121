#!/usr/bin/env bash
# Every test of the project: the Rust workspace, then each suite in scripts/tests.d/ in
# name order (each installs what it needs: a Python venv, Debian's chromium...). This is the
# README's test command and what CI runs (.ci/run). Every suite runs even when an earlier
# one fails; the summary names the ones that failed and the exit code is non-zero.
set -uo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"

failed=()
summary=()
run_suite() {
  local name="$1"
  shift
  echo "==> $name" >&2
  local start=$SECONDS
  if "$@"; then
    summary+=("ok     $name ($((SECONDS - start)) s)")
  else
    summary+=("FAILED $name ($((SECONDS - start)) s)")
    failed+=("$name")
  fi
}

run_suite "cargo test --workspace" cargo test --workspace
for suite in "$root"/scripts/tests.d/*.sh; do
  [[ -e "$suite" ]] || continue
  run_suite "scripts/tests.d/$(basename "$suite")" bash "$suite"
done

echo >&2
printf '%s\n' "${summary[@]}" >&2
if ((${#failed[@]})); then
  echo "test-all: ${#failed[@]} suite(s) failed: ${failed[*]}" >&2
  exit 1
fi
