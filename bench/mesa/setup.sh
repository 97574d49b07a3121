# Sourced by run.sh and quality.sh: installs what is missing (Debian/Ubuntu: Mesa's EGL and
# GL drivers, GL/EGL headers, libpng, a C compiler, python3, and assimp-testmodels for the
# real mesh of spider.toml), builds glbench and imgdiff
# (ours, in C) into build/ and texfilter (release); sets $here, $root, $build, $texfilter.
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"

packages=(libegl-dev libgl-dev libgles-dev libegl-mesa0 libgl1-mesa-dri libpng-dev gcc libc6-dev python3
  assimp-testmodels)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "bench/mesa: installing ${missing[*]}" >&2
  sudo=""
  [[ $(id -u) -eq 0 ]] || sudo="sudo"
  $sudo apt-get update
  $sudo apt-get install -y "${missing[@]}"
fi

build="$here/build"
mkdir -p "$build"
cc -O2 -Wall -o "$build/glbench" "$here/glbench.c" "$here/drawfile.c" -lEGL -lOpenGL -lpng -lm
cc -O2 -Wall -o "$build/imgdiff" "$here/imgdiff.c" -lpng

(cd "$root" && cargo build --release -p texfilter-cli)
texfilter="${CARGO_TARGET_DIR:-$root/target}/release/texfilter"
