#!/usr/bin/env bash
# Installs what piazza needs to build and run on Debian 12, once; quick when all is there.
#
# Build: cmake, ninja, g++, python3 (the shaderc crate builds glslang from source; Debian's
# libshaderc is unusable from Rust). Run: the Vulkan loader, Mesa's lavapipe, the Khronos
# validation layers, Xvfb and the X libraries winit loads at run time (dlopen, so not link errors).
# Tests: ImageMagick's `import`, with which the viewer tests capture the Xvfb screen; RenderDoc's
# command line and Python module, with which tests/renderdoc_capture.rs captures and replays.
set -euo pipefail

packages=(
  libvulkan1 mesa-vulkan-drivers vulkan-validationlayers vulkan-tools
  cmake ninja-build g++ python3 pkg-config
  xvfb xauth libxkbcommon-x11-0 libxcursor1 libxi6 libxrandr2 libx11-xcb1
  imagemagick
  renderdoccmd python3-renderdoc
)

if ! command -v dpkg-query >/dev/null 2>&1 || ! command -v apt-get >/dev/null 2>&1; then
  cat >&2 <<MSG
setup: this is not a Debian-like system, so nothing was installed. piazza needs:
  - a Vulkan 1.3 loader (libvulkan.so.1) and a driver (on a machine with no GPU: Mesa's lavapipe)
  - the Khronos validation layer (VK_LAYER_KHRONOS_validation), for tests and --validation
  - cmake, ninja, a C++ compiler and python3 (to build shaderc from source)
  - for the viewer under a virtual display: Xvfb, libxkbcommon-x11, libXcursor, libXi, libXrandr
  - for the viewer tests: ImageMagick (its `import` captures the virtual screen)
  - for the capture tests (optional): RenderDoc's renderdoccmd and its Python module
Debian package names: ${packages[*]}
MSG
  exit 1
fi

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$p")
done

if ((${#missing[@]} == 0)); then
  exit 0
fi

sudo=""
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null 2>&1 || { echo "setup: not root and no sudo; install: ${missing[*]}" >&2; exit 1; }
  sudo="sudo"
fi

echo "setup: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
