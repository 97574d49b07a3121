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

# What the later suites install from the network (the Python requirements, chromium,
# qemu-user), fetched while cargo compiles; each suite calls scripts/test-deps.sh itself
# too, which waits for this run and then finds everything there (or, if it failed, installs
# in the foreground and shows why). Its output: target/test-deps.log.
mkdir -p "$root/target"
(
  export TEST_DEPS_BACKGROUND=1
  scripts/test-deps.sh python
  if [[ "$(uname -m)" == "x86_64" ]]; then
    scripts/test-deps.sh debian qemu-x86_64=qemu-user
  fi
  scripts/test-deps.sh debian 'chromium|chromium-browser=chromium' chromedriver=chromium-driver
) >"$root/target/test-deps.log" 2>&1 &
deps_pid=$!

# (--no-fail-fast: every test binary runs and reports, not only those before the first to
# fail.)
run_suite "cargo test --workspace" cargo test --workspace --no-fail-fast
for suite in "$root"/scripts/tests.d/*.sh; do
  [[ -e "$suite" ]] || continue
  run_suite "scripts/tests.d/$(basename "$suite")" bash "$suite"
done

# (Every suite has waited for it already; this only reaps it.)
wait "$deps_pid" || true

echo >&2
printf '%s\n' "${summary[@]}" >&2
if ((${#failed[@]})); then
  echo "test-all: ${#failed[@]} suite(s) failed: ${failed[*]}" >&2
  exit 1
fi
