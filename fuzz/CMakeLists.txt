# libFuzzer targets (scripts/fuzz.sh): the glTF loader as .gltf and as .glb, and image reading.
foreach(format gltf glb)
  add_executable(fuzz_${format} fuzz_gltf.cpp)
  target_compile_definitions(fuzz_${format} PRIVATE MRCS_FUZZ_EXTENSION=".${format}"
                             MRCS_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
  list(APPEND fuzz_targets fuzz_${format})
endforeach()
add_executable(fuzz_image fuzz_image.cpp)
list(APPEND fuzz_targets fuzz_image)
foreach(target ${fuzz_targets})
  target_link_libraries(${target} PRIVATE mrcs_core)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()

# Writes the seed corpus: the scenes as embedded .gltf and .glb, rendered EXRs and PNGs, and
# truncated copies of each.
add_executable(fuzz_seeds fuzz_seeds.cpp)
target_link_libraries(fuzz_seeds PRIVATE mrcs_core)
target_include_directories(fuzz_seeds PRIVATE ${PROJECT_SOURCE_DIR}/tests)
