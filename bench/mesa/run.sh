#!/usr/bin/env bash
# texfilter against Mesa's llvmpipe and softpipe on the grazing plane, side by side.
#
# Installs what is missing (Debian/Ubuntu: Mesa's EGL and GL drivers, GL/EGL headers,
# libpng, a C compiler, python3), builds glbench and imgdiff (ours, in C) and texfilter
# (release), then runs compare.py, which prints one table and writes bench/mesa/out/.
# Every argument goes to compare.py: --size WxH, --frames N, --warmup N, --warmup-ms N,
# --softpipe-frames N, --rounds N, --threads N, --out DIR, --only ROWS (e.g. trilinear,mesh),
# --mesh-scene FILE (see `python3 compare.py --help`).
# Takes a few minutes (softpipe is slow); not part of the test suite.
set -euo pipefail

source "$(dirname "$0")/setup.sh"

cd "$here"
exec python3 "$here/compare.py" --texfilter "$texfilter" --glbench "$build/glbench" \
  --imgdiff "$build/imgdiff" --out "$here/out" "$@"
