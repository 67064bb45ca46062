#!/usr/bin/env bash
# Set up and build derg on Debian 12 (bookworm).
#
# 1. Installs the Debian packages that are missing (checked with dpkg-query first, so a second run
#    needs no network and no root). `apt-get update` runs only when something is missing.
# 2. Configures with CMake + Ninja and builds (incremental).
#
# Environment (all optional):
#   DERG_BUILD_DIR    build directory, relative to the repo root or absolute (default: build)
#   DERG_BUILD_TYPE   CMake build type (default: Release)
#   DERG_JOBS         parallel build jobs (default: number of cores)
#   DERG_CMAKE_ARGS   extra arguments for the CMake configure step (split on spaces)
#   DERG_SKIP_PACKAGES=1  do not check or install Debian packages (non-Debian hosts)
set -euo pipefail

export DEBIAN_FRONTEND=noninteractive

repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$repo_root"

log() { printf '[setup] %s\n' "$*" >&2; }
die() { printf '[setup] error: %s\n' "$*" >&2; exit 1; }

# Debian packages needed to build, test and run derg (GUI under Xvfb, headless EGL with llvmpipe,
# MP4 through ffmpeg). Installed with --no-install-recommends: this list is complete on its own.
DERG_PACKAGES=(
  # toolchain (g++ brings libgomp for OpenMP)
  g++ cmake ninja-build pkg-config git ca-certificates
  # core libraries (NLopt: the offline NLP of the invariance DSM and the D-MPC baseline's QPs)
  libeigen3-dev libyaml-cpp-dev libnlopt-cxx-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev clang-format
  # GUI: Dear ImGui (with its GLFW and OpenGL3 backends), stb, GLFW, GL/EGL headers and the
  # GLVND libraries CMake's FindOpenGL looks for (libOpenGL.so comes with libopengl-dev)
  libimgui-dev libstb-dev libglfw3-dev libgl-dev libegl-dev libgles-dev libopengl-dev libglvnd-dev
  # Mesa drivers: software rasteriser (llvmpipe) for GLX and EGL, surfaceless EGL
  libgl1-mesa-dri libglx-mesa0 libegl-mesa0
  # virtual display for GUI tests, video export
  xvfb xauth ffmpeg
  # DDS transport (derg agent, derg swarm): Cyclone DDS C library and its IDL compiler idlc
  cyclonedds-dev cyclonedds-tools
)

missing_packages() {
  local p status
  for p in "${DERG_PACKAGES[@]}"; do
    status="$(dpkg-query -W -f='${db:Status-Status}' "$p" 2>/dev/null || true)"
    [[ "$status" == "installed" ]] || printf '%s\n' "$p"
  done
}

install_packages() {
  if [[ "${DERG_SKIP_PACKAGES:-0}" == "1" ]]; then
    log "DERG_SKIP_PACKAGES=1: not checking Debian packages"
    return
  fi
  if ! command -v dpkg-query >/dev/null 2>&1; then
    log "dpkg-query not found: this is not a Debian system; install the equivalents of:"
    log "  ${DERG_PACKAGES[*]}"
    log "and re-run with DERG_SKIP_PACKAGES=1"
    exit 1
  fi
  local missing
  mapfile -t missing < <(missing_packages)
  if ((${#missing[@]} == 0)); then
    log "all ${#DERG_PACKAGES[@]} Debian packages already installed"
    return
  fi
  log "missing Debian packages: ${missing[*]}"
  if [[ "$(id -u)" != "0" ]]; then
    die "installing packages needs root; run as root, or first run as root:
  apt-get update && apt-get install -y --no-install-recommends ${missing[*]}"
  fi
  local apt_opts=(-y -q --no-install-recommends
    -o Dpkg::Options::=--force-confdef -o Dpkg::Options::=--force-confold)
  local attempt
  for attempt in 1 2 3; do
    if apt-get update -q </dev/null; then break; fi
    ((attempt < 3)) || die "apt-get update failed 3 times"
    log "apt-get update failed (attempt $attempt); retrying in 5 s"
    sleep 5
  done
  for attempt in 1 2 3; do
    if apt-get install "${apt_opts[@]}" "${missing[@]}" </dev/null; then break; fi
    ((attempt < 3)) || die "apt-get install failed 3 times"
    log "apt-get install failed (attempt $attempt); retrying in 5 s"
    sleep 5
  done
  mapfile -t missing < <(missing_packages)
  ((${#missing[@]} == 0)) || die "packages still missing after apt-get install: ${missing[*]}"
  log "installed the missing packages"
}

configure_and_build() {
  local build_dir="${DERG_BUILD_DIR:-build}"
  local build_type="${DERG_BUILD_TYPE:-Release}"
  local jobs="${DERG_JOBS:-$(nproc 2>/dev/null || echo 2)}"
  local extra=()
  # shellcheck disable=SC2206
  [[ -n "${DERG_CMAKE_ARGS:-}" ]] && extra=(${DERG_CMAKE_ARGS})

  local cache="$build_dir/CMakeCache.txt"
  if [[ -f "$cache" ]] && ! grep -q '^CMAKE_GENERATOR:INTERNAL=Ninja$' "$cache"; then
    die "$build_dir was configured with another CMake generator; remove it or set DERG_BUILD_DIR"
  fi
  # Configure on the first run; later runs re-configure only when the arguments change (Ninja
  # re-runs CMake by itself when a CMakeLists.txt or a globbed source list changes).
  local args=(-S "$repo_root" -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE="$build_type" "${extra[@]}")
  local stamp="$build_dir/.derg-configure-args"
  if [[ ! -f "$build_dir/build.ninja" || ! -f "$stamp" || "$(cat "$stamp")" != "${args[*]}" ]]; then
    log "configuring $build_dir ($build_type)"
    cmake "${args[@]}"
    printf '%s' "${args[*]}" >"$stamp"
  fi
  log "building $build_dir with $jobs jobs"
  cmake --build "$build_dir" -j "$jobs"
}

install_packages
configure_and_build
