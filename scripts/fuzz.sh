#!/usr/bin/env bash
# Builds the libFuzzer targets (clang-14, AddressSanitizer + UndefinedBehaviorSanitizer) into
# build-fuzz/ and runs each for SECONDS (default 60): the glTF loader on .gltf and on .glb files,
# and the image reading of `mrcs compare`. Seeds: the scenes, the files the tests write and
# truncated or flipped copies of them, and the regression inputs in tests/fuzz_regressions/.
# A finding stops the run with its input in build-fuzz/findings/; make it a regression test.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
bash scripts/setup.sh --no-build
CC=clang-14 CXX=clang++-14 cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=Debug -DMRCS_FUZZ=ON -DMRCS_MPI=OFF \
  -DMRCS_BUILD_TESTS=OFF >/dev/null
cmake --build build-fuzz --target fuzz_gltf fuzz_glb fuzz_image fuzz_seeds

# Absolute paths: the glTF targets work in a temporary folder of their own.
out="$PWD/build-fuzz"
seeds="$out/seeds"
rm -rf "$seeds"
"$out/fuzz/fuzz_seeds" "$seeds"
cp scenes/*.gltf "$seeds/gltf/"
mkdir -p "$out/findings"
# What mrcs takes as the memory available: below libFuzzer's -rss_limit_mb, so a file claiming
# gigabytes of pixels must be refused by the guards, not allocated.
export MRCS_MAX_MEMORY=1000000000
for target in gltf glb image; do
  mkdir -p "$out/corpus/$target"
  inputs=("$out/corpus/$target" "$seeds/$target")
  [ -d "tests/fuzz_regressions/$target" ] && inputs+=("$PWD/tests/fuzz_regressions/$target")
  echo "fuzz: $target for ${seconds} s" >&2
  # 2 GB of memory and 10 s per input at most: past either is a finding (an allocation the
  # guards should have refused, or a hang).
  # OpenImageIO's PNG reader leaks an error string on every truncated PNG (libpng longjmps over
  # its destructor): no leak checks on images; mrcs's own leaks show in the glTF targets and
  # the sanitized test suite.
  leaks=1
  [ "$target" = image ] && leaks=0
  ASAN_OPTIONS="detect_leaks=$leaks" "$out/fuzz/fuzz_$target" -max_total_time="$seconds" -rss_limit_mb=2048 \
    -timeout=10 -print_final_stats=1 -artifact_prefix="$out/findings/$target-" "${inputs[@]}"
done
