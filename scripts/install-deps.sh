#!/usr/bin/env bash
# Installs the Debian 12 packages the project builds and tests with. Idempotent: when every
# package is already there it installs nothing and touches no package list.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev            # pif core: linear algebra
  libceres-dev             # calibration and tracker refinement
  libopencv-dev            # camera calibration, ChArUco, Debevec/Robertson; video and the live window as plugins
  libpng-dev libjpeg62-turbo-dev libtiff-dev   # image files, straight on the format libraries
  libopenexr-dev           # EXR export/import of SH maps and frames
  libzstd-dev              # entropy coding of quantised DCT coefficients
  libcli11-dev             # command-line parsing of the pif command
  nlohmann-json3-dev       # JSON for --json output, rig.json, truth.json, metadata
  libgtest-dev libgmock-dev libbenchmark-dev   # tests and benchmarks
  libcamera-dev            # optional libcamera frame source
  linux-libc-dev           # <linux/videodev2.h>: the V4L2 frame source
  clang clang-format libclang-rt-14-dev        # libFuzzer, the format check, sanitizers
  libcpp-httplib-dev       # pif view: the local HTTP server of the WebGL2 viewer
  chromium                 # the viewer's browser test (headless WebGL2 on SwiftShader)
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${#missing[@]} missing packages: ${missing[*]}"
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
