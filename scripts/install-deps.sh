#!/usr/bin/env bash
# The single list of system dependencies of lcagent (Debian 12 packages).
# Idempotent: installs only what is missing and runs `apt-get update` at most once.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config ccache git
  # libtorch (CPU) and a fast BLAS for it: the reference BLAS is ~20x slower
  libtorch-dev libopenblas0-openmp
  # physics and headless rendering (Mesa EGL, surfaceless platform)
  libmujoco-dev libqhull-dev libmujoco-samples libegl-dev libgl-dev libegl-mesa0 libgl1-mesa-dri libglx-mesa0
  # data, tokenizers, parallelism, video
  libhdf5-dev libsentencepiece-dev sentencepiece libopenmpi-dev openmpi-bin
  libavcodec-dev libavformat-dev libavutil-dev libswscale-dev
  # CLI, config, logging, images, HTTP
  libcli11-dev nlohmann-json3-dev libtomlplusplus-dev libspdlog-dev libfmt-dev libstb-dev
  libcpp-httplib-dev libssl-dev zlib1g-dev
  # tests, benchmarks, plots
  libgtest-dev libgmock-dev libbenchmark-dev python3-matplotlib python3-numpy python3-h5py python3-pytest
  # the Python module
  pybind11-dev python3-dev
  # a TrueType font for the text drawn on videos (stb_truetype)
  fonts-dejavu-core
  # a headless browser that checks the report pages (scripts/check_html.py)
  chromium
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
echo "install-deps: installing ${#missing[@]} packages: ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
