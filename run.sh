#!/usr/bin/env bash
# Installs missing Debian packages, builds Metamorph (Release, into build/) and opens the editor on
# the T-U demo. Without a display it runs the headless T-U demo through metamorph-cli instead and
# prints where the output is. Extra arguments are passed to the editor (e.g. another project).
set -euo pipefail
cd "$(dirname "$0")"
.ci/ensure-deps
export CCACHE_DIR=${CCACHE_DIR:-$HOME/.cache/ccache}
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)"
# The cow-triceratops demo's meshes are third-party files kept outside the repository (issue 22):
# copy them from ../shared/assets, checked by SHA-256, where that folder exists.
if [ -d ../shared/assets ]; then
  build/app/metamorph-cli demo-assets --from ../shared/assets --out assets >/dev/null
else
  echo "note: ../shared/assets not found, so the cow-triceratops demo's meshes (cow.obj, triceratops.obj) are not" \
       "in assets/; their public sources are in assets/README.md, and" \
       "'build/app/metamorph-cli demo-assets --from DIR --out assets' puts them in place." >&2
fi

project=assets/T-U.mmproj
if [ -n "${DISPLAY:-}${WAYLAND_DISPLAY:-}" ] && [ -x build/app/metamorph ]; then
  exec build/app/metamorph "${@:-$project}"
fi

echo "No display found: running the headless T-U demo with metamorph-cli."
out=out/T-U
mkdir -p "$out"
build/app/metamorph-cli info "$project" > "$out/info.json"
build/app/metamorph-cli decompose "$project" --out "$out" > "$out/decompose.json"
if build/app/metamorph-cli morph --help >/dev/null 2>&1; then
  build/app/metamorph-cli morph "$project" --frames 30 --out "$out/frames"
fi
echo "Done. Output in $(pwd)/$out:"
ls -1 "$out"
