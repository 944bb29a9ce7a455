#!/usr/bin/env bash
# Installs exactly the Debian 12 packages lctrack needs to build, test and run
# (clang-14, its sanitizer and libFuzzer runtimes and llvm-14's symbolizer:
# the sanitizer stage of scripts/test.sh; GNU parallel: the local and ssh
# engine of `lctrack dataset`, docs/dataset.md).
# Idempotent: when everything is present it only checks (no apt-get update).
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config
  libeigen3-dev
  libopencv-dev
  libosmesa6-dev
  libtinygltf-dev
  liburdfdom-dev
  nlohmann-json3-dev
  catch2
  libcli11-dev
  libbenchmark-dev
  python3
  parallel
  clang-14 libclang-rt-14-dev llvm-14
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
if [[ $(id -u) -ne 0 ]]; then
  if command -v sudo >/dev/null 2>&1; then SUDO="sudo"; else
    echo "install-deps: need root or sudo to install: ${missing[*]}" >&2; exit 1
  fi
fi

echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
