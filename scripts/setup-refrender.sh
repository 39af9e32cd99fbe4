#!/usr/bin/env bash
# Installs the reference renderer (tools/refrender: the Khronos glTF Sample Renderer in headless
# Chromium) that scripts/fidelity.py compares piazza with. Not needed to build, run or test piazza.
# Debian 12: chromium, Node.js with npm, Python 3's numpy and Pillow from Debian's packages, then
# the harness's npm packages from its lock file (`npm ci`, into tools/refrender/node_modules).
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(chromium python3-numpy python3-pil)
command -v node >/dev/null 2>&1 || packages+=(nodejs)
command -v npm >/dev/null 2>&1 || packages+=(npm)

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$p")
done
if ((${#missing[@]})); then
  sudo=""
  [[ $(id -u) -eq 0 ]] || sudo="sudo"
  echo "setup-refrender: installing ${missing[*]}" >&2
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
fi

# A python3 on PATH that is not Debian's (pyenv, a virtual environment) does not see Debian's
# numpy and Pillow: it gets them from PyPI.
if ! python3 -c 'import numpy, PIL' 2>/dev/null; then
  echo "setup-refrender: $(command -v python3) lacks numpy or Pillow; installing them with pip" >&2
  python3 -m pip install --quiet numpy pillow
fi

cd tools/refrender
npm ci --no-audit --no-fund
echo "setup-refrender: ready (node tools/refrender/render.mjs; see tools/refrender/README.md)"
