#!/usr/bin/env bash
# The default build on CPUs without and with x86-64-v3, under QEMU's user-mode emulation:
# on a Westmere (SSE4.2, no AVX) the command line must run the baseline code, on a Haswell
# (AVX2, FMA) the v3 code (`bench --json` says which: texfilter::cpu), and on both it must
# render the same bytes as this machine does for the kernels whose two codes differ most
# (trilinear's AVX2 gathers, EWA's texel and weight gathers, Feline, the wide resolve).
# The Python module must import and render the same image on both. Installs qemu-user
# with apt-get when missing. Under a minute.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
cd "$root"
if [[ "$(uname -m)" != "x86_64" ]]; then
  echo "25-old-cpu: not an x86-64 machine; nothing to check" >&2
  exit 0
fi
"$root/scripts/test-deps.sh" debian qemu-x86_64=qemu-user
# The binary `cargo test --workspace` built (see 30-browser.sh).
cargo test --workspace --no-run --quiet
bin="$root/target/debug/texfilter"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
failed=0
ok() { echo "ok     $*" >&2; }
fail() { echo "FAILED $*" >&2; failed=1; }

renders=(
  "trilinear --color linear"
  "ewa --color linear"
  "feline16"
  "trilinear --spp 4 --pixel-filter gaussian"
)
for i in "${!renders[@]}"; do
  # shellcheck disable=SC2086
  "$bin" render --size 64x48 --filter ${renders[$i]} -o "$out/native-$i.png"
done
declare -A code=([Westmere]=portable [Haswell]=x86-64-v3)
for cpu in Westmere Haswell; do
  got="$(qemu-x86_64 -cpu "$cpu" "$bin" bench --size 16x16 --frames 1 --warmup 0 --warmup-ms 0 \
    --filters trilinear --json 2>&1 | grep -o '"code": "[^"]*"' || true)"
  if [[ "$got" == "\"code\": \"${code[$cpu]}\"" ]]; then
    ok "the command line on a $cpu runs the ${code[$cpu]} code"
  else
    fail "the command line on a $cpu: expected the ${code[$cpu]} code, got: $got"
  fi
  for i in "${!renders[@]}"; do
    set +e
    # shellcheck disable=SC2086
    qemu-x86_64 -cpu "$cpu" "$bin" render --size 64x48 --filter ${renders[$i]} \
      -o "$out/$cpu-$i.png" 2>"$out/err"
    rc=$?
    set -e
    if [[ $rc -eq 0 ]] && cmp -s "$out/native-$i.png" "$out/$cpu-$i.png"; then
      ok "$cpu renders ${renders[$i]} as this machine does"
    else
      fail "$cpu render ${renders[$i]}: exit $rc, $(head -c 300 "$out/err"), same bytes: $(cmp -s "$out/native-$i.png" "$out/$cpu-$i.png" && echo yes || echo no)"
    fi
  done
done

py="$root/target/py-venv/bin/python"
if [[ -x "$py" ]] && "$py" -c "import texfilter" 2>/dev/null; then
  render='
import hashlib, sys
import texfilter
img = texfilter.render("grazing-plane", "trilinear", size=(48, 32), color="linear")
print(hashlib.sha256(img.color.tobytes()).hexdigest())
'
  native="$("$py" -c "$render")"
  for cpu in Westmere Haswell; do
    set +e
    got="$(qemu-x86_64 -cpu "$cpu" "$py" -c "$render" 2>"$out/err")"
    rc=$?
    set -e
    if [[ $rc -eq 0 && "$got" == "$native" ]]; then
      ok "the Python module on a $cpu renders as this machine does"
    else
      fail "the Python module on a $cpu: exit $rc, $(head -c 300 "$out/err"), digest $got against $native"
    fi
  done
else
  fail "no Python venv with texfilter (20-python.sh makes it, and runs before this)"
fi
exit $failed
