#!/usr/bin/env bash
# Installs the Debian packages that isf needs to build and test, when they are missing.
# With root (or sudo without a password) it installs them; otherwise it prints the exact command.
set -euo pipefail

packages=(
  cmake ninja-build g++ make pkg-config ccache
  llvm-19-dev                   # the JIT (the shared libLLVM.so)
  libzstd-dev zlib1g-dev        # LLVMConfig.cmake checks for them
  libopenimageio-dev openimageio-tools   # image output (tools: the CMake config checks for them)
  libpng-dev                    # PNG output without the OpenImageIO module (0.3 s to load)
  catch2                        # tests (Catch2 v2)
  libedit-dev                   # isfc repl: line editing and history (BSD licence)
  tmux                          # the REPL test drives a terminal session
  clang-19 libclang-rt-19-dev   # make fuzz: clang, libFuzzer and clang's sanitizer runtimes
  libsdl2-dev                   # the preview window (without it isfc is built without one)
  xvfb x11-apps xdotool         # the window's tests: a private X server, xwd for screenshots, xdotool for input
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "setup: installing missing packages: ${missing[*]}" >&2
cmd=(apt-get install -y --no-install-recommends "${missing[@]}")
if [ "$(id -u)" -eq 0 ]; then
  SUDO=()
elif command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null; then
  SUDO=(sudo)
else
  echo "setup: not root; run this, then try again:" >&2
  echo "  sudo apt-get update && sudo ${cmd[*]}" >&2
  exit 1
fi
export DEBIAN_FRONTEND=noninteractive
"${SUDO[@]}" apt-get update -q >&2 || true
"${SUDO[@]}" "${cmd[@]}" >&2
