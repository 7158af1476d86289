find_package(GTest REQUIRED)
add_executable(mrcs_tests
  test_alpha_mask.cpp
  test_bias_compensation.cpp
  test_brdf.cpp
  test_camera.cpp
  test_cli.cpp
  test_clustering.cpp
  test_compare.cpp
  test_edge_sampling.cpp
  test_error_text.cpp
  test_full_renderer.cpp
  test_glossy.cpp
  test_fuzz_regressions.cpp
  test_gltf_loader.cpp
  test_hemicube.cpp
  test_image_io.cpp
  test_interrupt.cpp
  test_lightcuts.cpp
  test_lightcuts_method.cpp
  test_lightslice.cpp
  test_log.cpp
  test_materials.cpp
  test_method_registry.cpp
  test_progress.cpp
  test_mrcs.cpp
  test_passes.cpp
  test_random_lights.cpp
  test_ray_tracer.cpp
  test_resource_guard.cpp
  test_settings.cpp
  test_sky.cpp
  test_sparse_reference.cpp
  test_study.cpp
  test_tev.cpp
  test_vpl.cpp
)
# OpenImageIO: the image tests write files in formats and layouts mrcs itself does not.
target_link_libraries(mrcs_tests PRIVATE mrcs_core GTest::gtest_main PkgConfig::OIIO)
target_compile_definitions(mrcs_tests PRIVATE
  MRCS_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes"
  MRCS_STUDIES_DIR="${PROJECT_SOURCE_DIR}/studies"
  MRCS_FUZZ_REGRESSIONS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fuzz_regressions"
  MRCS_BINARY="$<TARGET_FILE:mrcs>")
add_dependencies(mrcs_tests mrcs)
include(GoogleTest)
# Each build tree's tests write under a folder of their own, so that two checkouts' suites running
# at once do not overwrite each other's files in one /tmp/mrcs_tests.
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/tmp)
gtest_discover_tests(mrcs_tests DISCOVERY_TIMEOUT 60
                     PROPERTIES ENVIRONMENT "TMPDIR=${CMAKE_CURRENT_BINARY_DIR}/tmp")

# Under mpirun -np 2 when built with MPI; without it, the binary must refuse to run as ranks.
if(MPI_CXX_FOUND)
  foreach(case renders passes study failing-rank dead-rank)
    add_test(NAME mpi_${case} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_mpi.sh $<TARGET_FILE:mrcs>
             ${PROJECT_SOURCE_DIR}/scenes ${case})
  endforeach()
else()
  add_test(NAME without_mpi_refuses_ranks COMMAND bash -c
           "out=$(OMPI_COMM_WORLD_SIZE=2 \"$0\" render \"$1\" --width 8 -o \"$2\" 2>&1) && exit 1; echo \"$out\" | grep -q 'built without MPI' && [ ! -e \"$2\" ]"
           $<TARGET_FILE:mrcs> ${PROJECT_SOURCE_DIR}/scenes/cornell_box.gltf ${CMAKE_CURRENT_BINARY_DIR}/without_mpi.exr)
endif()
