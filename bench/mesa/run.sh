#!/usr/bin/env bash
# texfilter against Mesa's llvmpipe and softpipe on the grazing plane, side by side.
#
# Installs what is missing (Debian/Ubuntu: Mesa's EGL and GL drivers, GL/EGL headers,
# libpng, a C compiler, python3), builds glbench and imgdiff (ours, in C) and texfilter
# (release), then runs compare.py, which prints one table and writes bench/mesa/out/.
# Every argument goes to compare.py: --size WxH, --frames N, --warmup N,
# --softpipe-frames N, --threads N, --out DIR (see `python3 compare.py --help`).
# Takes a few minutes (softpipe is slow); not part of the test suite.
set -euo pipefail

here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"

packages=(libegl-dev libgl-dev libgles-dev libegl-mesa0 libgl1-mesa-dri libpng-dev gcc libc6-dev python3)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "run.sh: installing ${missing[*]}" >&2
  sudo=""
  [[ $(id -u) -eq 0 ]] || sudo="sudo"
  $sudo apt-get update
  $sudo apt-get install -y "${missing[@]}"
fi

build="$here/build"
mkdir -p "$build"
cc -O2 -Wall -o "$build/glbench" "$here/glbench.c" -lEGL -lOpenGL -lpng -lm
cc -O2 -Wall -o "$build/imgdiff" "$here/imgdiff.c" -lpng

(cd "$root" && cargo build --release -p texfilter-cli)
texfilter="${CARGO_TARGET_DIR:-$root/target}/release/texfilter"

cd "$here"
exec python3 "$here/compare.py" --texfilter "$texfilter" --glbench "$build/glbench" \
  --imgdiff "$build/imgdiff" --out "$here/out" "$@"
