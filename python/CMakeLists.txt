# The compiled half of `import mrcs` (docs/DESIGN.md section 16), built by scikit-build-core.
find_package(Python 3.11 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(nanobind CONFIG REQUIRED)
nanobind_add_module(_mrcs src/module.cpp)
target_link_libraries(_mrcs PRIVATE mrcs_core)
target_compile_options(_mrcs PRIVATE -Wall -Wextra)
# mrcs.__version__
target_compile_definitions(_mrcs PRIVATE MRCS_VERSION="${PROJECT_VERSION}")
install(TARGETS _mrcs LIBRARY DESTINATION mrcs COMPONENT python)
