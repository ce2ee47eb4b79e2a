#!/usr/bin/env bash
# Installs every build and test dependency of Groundwork from Debian's archive.
# Safe to run more than once: apt-get skips what is already installed.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config
  dpkg-dev file  # cpack -G DEB: dpkg-shlibdeps computes the package's Depends, file finds the ELF files
  lld  # the linker CMake picks when it is there: the tests and the executable link several times faster
  qt6-base-dev qt6-base-dev-tools libqt6opengl6-dev qt6-charts-dev qt6-svg-dev qt6-websockets-dev
  libvtk9-dev libpcl-dev libopencv-dev libeigen3-dev nlohmann-json3-dev libcurl4-openssl-dev
  libopencv-contrib-dev  # the aruco module: ChArUco boards for camera-to-base calibration
  libsqlite3-dev libssl-dev liborocos-kdl-dev liburdfdom-dev libyaml-cpp-dev
  libpng-dev  # PNG files are read and written through libpng (core/png_codec.h), not imgcodecs
  xvfb xauth x11-utils libgl1-mesa-dri mesa-utils locales
  openssl  # the HTTP client test runs a real TLS server (openssl s_server) with a self-signed certificate
  # recordings: ROS 1 bags (rosbag_storage's headers include ROS 2's pluginlib, class_loader,
  # rcpputils and ament_index headers) and MCAP chunks; the tests write bags with Debian's rosbag
  librosbag-storage-dev libsensor-msgs-dev libtf2-msgs-dev pluginlib-dev libclass-loader-dev
  librcpputils-dev libament-index-cpp-dev libzstd-dev liblz4-dev zlib1g-dev
  python3-rosbag python3-sensor-msgs python3-tf2-msgs python3-numpy python3-opencv
  python3-onnx  # the ONNX segmenter's tests build their YOLOv8-seg-layout network with onnx.helper
  libnanoflann-dev  # the k-d tree of the LiDAR confidence (header only)
  # geometry: FCL (the collision library under MoveIt) for the verifier's swept hand and held
  # object against the cloud; Bullet for the evaluation's physics simulation of the true cell
  libfcl-dev libbullet-dev
  gcovr  # scripts/coverage.sh: line and branch coverage per stage of a --coverage build
  libopen3d-dev  # bench only: groundwork bench perceive --peers runs Open3D beside Groundwork
  # the API key store: QtKeychain, and for its test a real Secret Service on a private D-Bus bus
  qtkeychain-qt6-dev gnome-keyring libsecret-tools dbus-daemon dbus-bin
)

# Optional, only with --fuzz (scripts/fuzz.sh asks for it): clang and libFuzzer's runtime with
# the sanitizers, for the fuzz targets in fuzz/. The normal build and the tests do not need them.
if [ "${1:-}" = "--fuzz" ]; then
  PACKAGES+=(clang libclang-rt-14-dev)
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

# Node.js runs the third-party mock model server and the OpenAPI schema extraction in the tests.
if ! command -v npm >/dev/null 2>&1; then missing+=(nodejs npm); fi

if [ "${#missing[@]}" -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages already installed"
else
  echo "install-deps: installing ${#missing[@]} packages: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq "${missing[@]}"
fi

# The locale tests run the CLI and the workbench on decimal-comma desktops (German, French).
for loc in de_DE.UTF-8 fr_FR.UTF-8; do
  if ! locale -a 2>/dev/null | grep -qix "${loc/UTF-8/utf8}"; then
    echo "install-deps: generating locale ${loc}"
    $SUDO sed -i "s/^# *${loc} UTF-8/${loc} UTF-8/" /etc/locale.gen
    grep -q "^${loc} UTF-8" /etc/locale.gen || echo "${loc} UTF-8" | $SUDO tee -a /etc/locale.gen >/dev/null
    $SUDO locale-gen >/dev/null
  fi
done

bash "$(dirname "$0")/install-test-peers.sh"
echo "install-deps: done"
