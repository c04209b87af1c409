#!/usr/bin/env bash
# Installs every Debian package sblimp's build, tests and tools need.
# This is the one place the package list lives. Idempotent: it installs only
# what is missing, and uses sudo when not run as root.
set -euo pipefail

PACKAGES=(
  # toolchain
  build-essential cmake ninja-build pkg-config ccache git
  # middleware: Cyclone DDS C API; -tools brings idlc (-dev only recommends it)
  cyclonedds-dev cyclonedds-tools
  # maths, physics, logging
  libeigen3-dev libbullet-dev libspdlog-dev libfmt-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # config, command lines, radio, recording
  libyaml-cpp-dev libcli11-dev libusb-1.0-0-dev libsqlite3-dev
  # plots
  gnuplot-nox
  # fuzzing the CRTP decoder (libFuzzer)
  clang-14 libclang-rt-14-dev
  # building the Crazyflie SITL firmware for tests/bridge/sitl: its build
  # runs `python` (not python3) and the tick-type fix is applied with patch
  python-is-python3 patch
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q '^install ok installed$'; then
    missing+=("$p")
  fi
done

if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "install-deps: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
  SUDO=sudo
fi

echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
