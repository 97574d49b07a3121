#!/usr/bin/env bash
# Fails when the Python binding alone (what maturin builds: `-p texfilter-py`) would resolve
# other features for a shared crate than `cargo test --workspace` does. Cargo compiles a
# crate once per feature set, so any difference makes the Python suite's wheel compile
# that crate, and everything above it (the texfilter library: minutes), a second time
# instead of reusing the test build. The fix it prints: pin the missing features in
# crates/texfilter-py/Cargo.toml's "Feature pins" list.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"

# One line per crate and version, with its features: `name vX.Y.Z [f1,f2]`.
features() {
  cargo tree "$@" -f '{p} [{f}]' --prefix none --no-dedupe | sed -E 's/ \([^)]*\)//g' | sort -u
}
binding="$(features -p texfilter-py -e normal,build)"
workspace="$(features --workspace -e normal,build,dev)"

python3 - "$binding" "$workspace" <<'PY'
import re
import sys

def parse(text):
    crates = {}
    for line in text.splitlines():
        m = re.match(r"(\S+ v\S+) \[(.*)\]", line.strip())
        if m:
            crates.setdefault(m.group(1), set()).update(f for f in m.group(2).split(",") if f)
    return crates

binding, workspace = parse(sys.argv[1]), parse(sys.argv[2])
differ = [c for c in sorted(binding) if c in workspace and binding[c] != workspace[c]]
for crate in differ:
    print(f"check-feature-parity: {crate}: the binding alone resolves "
          f"{sorted(binding[crate]) or 'no features'}, the workspace {sorted(workspace[crate])}",
          file=sys.stderr)
if differ:
    print("check-feature-parity: pin the workspace's features for these crates in "
          "crates/texfilter-py/Cargo.toml, so the Python suite's wheel reuses the test build",
          file=sys.stderr)
    sys.exit(1)
print(f"check-feature-parity: {len(binding)} crates of the binding resolve as in the workspace",
      file=sys.stderr)
PY
