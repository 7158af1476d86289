#!/usr/bin/env bash
# Installs every dependency of mrcs from Debian 12 packages and builds it (Release) into build/,
# then the Python module into .venv (pip, over the same build/: the core library is compiled once);
# --no-build installs only. Run as root on a fresh machine; safe to run again (apt-get and cmake
# skip what is done).
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake ninja-build pkg-config
  libembree-dev libtbb-dev libopenimageio-dev openimageio-tools libopenexr-dev
  libtinygltf-dev libglm-dev libgtest-dev libcli11-dev nlohmann-json3-dev libeigen3-dev
  python3 python3-numpy python3-matplotlib
  python3-venv python3-dev  # .venv and the module's build (docs/DESIGN.md section 16)
  clang-14 libclang-rt-14-dev libfuzzer-14-dev  # scripts/fuzz.sh: clang, its sanitizer runtimes, libFuzzer
  libopenmpi-dev openmpi-bin  # mpirun -np P mrcs ... (docs/DESIGN.md section 10; the build works without)
  chromium chromium-driver  # the study report's browser tests (python/tests/test_report.py, docs/DESIGN.md section 19)
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q
  apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

[ "${1:-}" = "--no-build" ] && exit 0
# pip's configure below (SKBUILD) adds the module to build/; this one leaves it to pip.
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release '-USKBUILD*' >/dev/null
cmake --build build
# The Python module (docs/DESIGN.md section 16): pip builds it with the venv's nanobind and
# scikit-build-core in build/ (pyproject.toml), where only the module itself is left to compile.
[ -x .venv/bin/python ] || /usr/bin/python3 -m venv .venv
.venv/bin/pip install -q -r python/requirements.txt
.venv/bin/pip install -q --no-build-isolation .
