cmake_minimum_required(VERSION 3.22)
project(mrcs VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
option(MRCS_NATIVE "Optimise for the building machine's CPU (-march=native) instead of any x86-64 with SSE4.2" OFF)
option(MRCS_BUILD_TESTS "Build the GoogleTest suite" ON)
option(MRCS_SANITIZE "Instrument everything with AddressSanitizer and UndefinedBehaviorSanitizer (scripts/test.sh --sanitize)" OFF)

option(MRCS_MPI "Run as MPI ranks under mpirun/srun when MPI is found (docs/DESIGN.md section 10)" ON)
option(MRCS_FUZZ "Build the libFuzzer targets in fuzz/ (clang; scripts/fuzz.sh)" OFF)

if(MRCS_FUZZ)
  # Coverage for libFuzzer in every mrcs source; the fuzz targets link libFuzzer's main.
  add_compile_options(-O1 -g -fno-omit-frame-pointer -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
elseif(MRCS_SANITIZE)
  # -O1 keeps the run fast enough for the whole suite; every UB report fails the run.
  add_compile_options(-O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(embree 3.13 REQUIRED)
find_package(TBB REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
# OpenImageIO's CMake config is broken on Debian 12 (it wants opencv4 headers): use pkg-config.
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
pkg_check_modules(TINYGLTF REQUIRED IMPORTED_TARGET tinygltf)

add_library(mrcs_core
  src/bias_compensation.cpp
  src/brdf.cpp
  src/camera.cpp
  src/clustering.cpp
  src/compare.cpp
  src/environment.cpp
  src/error_text.cpp
  src/false_colour.cpp
  src/flag_checks.cpp
  src/full_renderer.cpp
  src/edge_sampling.cpp
  src/gather.cpp
  src/gltf_loader.cpp
  src/hemicube.cpp
  src/image.cpp
  src/image_io.cpp
  src/interrupt.cpp
  src/lightcuts.cpp
  src/lightslice.cpp
  src/log.cpp
  src/matrix.cpp
  src/method.cpp
  src/method_flags.cpp
  src/method_registry.cpp
  src/methods/full_method.cpp
  src/methods/lightcuts_method.cpp
  src/methods/lightslice_method.cpp
  src/methods/mrcs_method.cpp
  src/methods/path_method.cpp
  src/methods/random_method.cpp
  src/mrcs.cpp
  src/npy.cpp
  src/output_paths.cpp
  src/overlay.cpp
  src/parse_error.cpp
  src/path_tracer.cpp
  src/pixel_blocks.cpp
  src/pipeline.cpp
  src/prepare.cpp
  src/progress.cpp
  src/random_lights.cpp
  src/ranks.cpp
  src/ray_tracer.cpp
  src/render_flags.cpp
  src/render_settings.cpp
  src/settings.cpp
  src/report.cpp
  src/resource_guard.cpp
  src/row_sampling.cpp
  src/scene.cpp
  src/study.cpp
  src/study_runner.cpp
  src/threading.cpp
  src/vpl.cpp
)
target_include_directories(mrcs_core PUBLIC include)
# The Python module (python/) links it into a shared object: the same objects serve both.
set_target_properties(mrcs_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_link_libraries(mrcs_core
  PUBLIC nlohmann_json::nlohmann_json Eigen3::Eigen TBB::tbb CLI11::CLI11
  PRIVATE embree PkgConfig::OIIO PkgConfig::TINYGLTF)
target_compile_options(mrcs_core PRIVATE -Wall -Wextra)
if(MRCS_MPI)
  find_package(MPI COMPONENTS CXX)
endif()
if(MPI_CXX_FOUND)
  target_compile_definitions(mrcs_core PRIVATE MRCS_WITH_MPI)
  target_link_libraries(mrcs_core PRIVATE MPI::MPI_CXX)
  message(STATUS "mrcs: with MPI ${MPI_CXX_VERSION}")
else()
  message(STATUS "mrcs: without MPI (one process)")
endif()
# Portable by default (docs/DESIGN.md section 11): a cluster's nodes need not be the building machine.
# Embree picks its own kernels at run time either way.
if(MRCS_NATIVE)
  set(MRCS_ARCH_FLAGS -march=native)
else()
  set(MRCS_ARCH_FLAGS -march=x86-64-v2)
endif()
# sqrt as one instruction, without the branch that would set errno for a negative argument: the
# shadow-ray setup's two square roots a lane (docs/BENCHMARKS.md); nothing reads errno after maths.
# -fno-trapping-math (clang's default; it changes no value, only whether an operation may raise a
# floating-point exception flag, which nothing reads) lets GCC compute both sides of a select, so
# that the packet set-up's loops over lanes vectorise.
list(APPEND MRCS_ARCH_FLAGS -fno-math-errno -fno-trapping-math)
target_compile_options(mrcs_core PUBLIC ${MRCS_ARCH_FLAGS})
# What reports say the binary was built with.
string(TOUPPER "${CMAKE_BUILD_TYPE}" MRCS_BUILD_TYPE_UPPER)
list(JOIN MRCS_ARCH_FLAGS " " MRCS_ARCH_TEXT)
string(STRIP "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${MRCS_BUILD_TYPE_UPPER}} ${MRCS_ARCH_TEXT}" MRCS_BUILD_FLAGS)
set_source_files_properties(src/report.cpp PROPERTIES COMPILE_DEFINITIONS
  "MRCS_BUILD_COMPILER=\"${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}\";MRCS_BUILD_FLAGS=\"${MRCS_BUILD_FLAGS}\"")

add_executable(mrcs
  src/cli/main.cpp
  src/cli/batch_command.cpp
  src/cli/bench_command.cpp
  src/cli/compare_command.cpp
  src/cli/matrix_command.cpp
  src/cli/methods_command.cpp
  src/cli/render_command.cpp
)
target_link_libraries(mrcs PRIVATE mrcs_core)
target_compile_definitions(mrcs PRIVATE MRCS_VERSION="${PROJECT_VERSION}")
target_compile_options(mrcs PRIVATE -Wall -Wextra)

if(MRCS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MRCS_FUZZ)
  add_subdirectory(fuzz)
endif()
# `pip install .` (scikit-build-core, pyproject.toml) configures this project with SKBUILD set.
if(SKBUILD)
  add_subdirectory(python)
endif()

# GCC 12 reports Eigen's AVX-512 kernels as maybe-uninitialized (a known false positive).
set_source_files_properties(src/clustering.cpp PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
