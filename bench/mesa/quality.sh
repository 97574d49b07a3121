#!/usr/bin/env bash
# texfilter's filters against Mesa's llvmpipe and softpipe, scored on one reference per
# case: the checker and two photographs on the grazing plane, the checker on rotated-plane
# and tunnel (see quality.py). Installs and builds what run.sh does, fetches the two
# photographs (astronaut.png and brick.png, 512x512, from the scikit-image wheel on PyPI,
# skimage/data/) into out/photos, then runs quality.py, which prints the tables and the
# checks and writes out/quality/, and Mesa's images of the demo's scene into out/demo-mesa/
# (for `texfilter demo --mesa-images bench/mesa/out/demo-mesa`). Arguments go to quality.py
# (--spp N, --out DIR). A few minutes; not part of the test suite.
set -euo pipefail
source "$(dirname "$0")/setup.sh"

photos="$here/out/photos"
if [[ ! -f "$photos/astronaut.png" || ! -f "$photos/brick.png" ]]; then
  mkdir -p "$photos"
  wheel_dir="$(mktemp -d)"
  trap 'rm -rf "$wheel_dir"' EXIT
  python3 -m pip download --quiet --no-deps --only-binary=:all: --python-version 3.11 \
    --platform manylinux_2_28_x86_64 --dest "$wheel_dir" "scikit-image==0.26.0"
  python3 - "$wheel_dir" "$photos" <<'PY'
import glob, sys, zipfile
wheel = glob.glob(f"{sys.argv[1]}/scikit_image-*.whl")[0]
with zipfile.ZipFile(wheel) as z:
    for name in ("astronaut.png", "brick.png"):
        with open(f"{sys.argv[2]}/{name}", "wb") as f:
            f.write(z.read(f"skimage/data/{name}"))
PY
fi

cd "$here"
exec python3 "$here/quality.py" --texfilter "$texfilter" --glbench "$build/glbench" \
  --photos "$photos" --out "$here/out/quality" --demo-out "$here/out/demo-mesa" "$@"
