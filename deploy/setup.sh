#!/usr/bin/env bash
# Installs the Debian 12 packages Foos needs (idempotent) and builds the project into build/.
# usage: deploy/setup.sh [--no-install] [--debug]   (BUILD_DIR to choose the build folder)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build_dir=${BUILD_DIR:-$here/build}
build_type=Release
install=1
for arg in "$@"; do
  case $arg in
    --no-install) install=0 ;;
    --debug) build_type=Debug ;;
    -h|--help) sed -n 2,3p "$0"; exit 0 ;;
    *) echo "setup.sh: unknown option '$arg' (try --no-install or --debug)" >&2; exit 2 ;;
  esac
done

packages=(
  # toolchain
  build-essential cmake ninja-build pkg-config git ca-certificates
  # libraries of the design
  libbox2d-dev libeigen3-dev libopencv-dev libopencv-contrib-dev libyaml-cpp-dev libcli11-dev
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools libprotobuf-dev protobuf-compiler zlib1g-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # compose file validation in the tests
  docker-compose
  # DDS Security's certificates and signed documents (deploy/security/make-certs.sh); the bus
  # hashes certificate subjects with libcrypto (services/bus/src/identity.cpp)
  openssl libssl-dev
)

if [[ $install == 1 ]]; then
  missing=()
  for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
  done
  if ((${#missing[@]})); then
    sudo=""
    [[ $(id -u) == 0 ]] || sudo=sudo
    echo "setup.sh: installing ${missing[*]}"
    export DEBIAN_FRONTEND=noninteractive
    $sudo apt-get update -qq
    $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
  fi
fi

jobs=$(nproc 2>/dev/null || echo 2)
cmake -S "$here" -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=$build_type
cmake --build "$build_dir" -j "$jobs"
