cmake_minimum_required(VERSION 3.25)
project(partasm VERSION 0.1.0 DESCRIPTION "Assembles furniture meshes made of separate parts"
        LANGUAGES C CXX)

# ---- options (docs/architecture.md) -------------------------------------------------------------
option(PARTASM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(PARTASM_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(PARTASM_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(PARTASM_WITH_MPI "Distributed preprocessing through Open MPI (when found)" ON)
option(PARTASM_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
option(PARTASM_USE_CCACHE "Compile through ccache when it is installed (faster rebuilds)" ON)
option(PARTASM_FUZZ "Build only io/ and the libFuzzer targets of tests/fuzz (clang; scripts/fuzz.sh)" OFF)

if(PARTASM_USE_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  find_program(PARTASM_CCACHE ccache)
  if(PARTASM_CCACHE)
    # base_dir makes the cache hit across clones and worktrees in other folders.
    set(_launcher /usr/bin/env "CCACHE_BASEDIR=${CMAKE_SOURCE_DIR}" "${PARTASM_CCACHE}")
    set(CMAKE_C_COMPILER_LAUNCHER ${_launcher})
    set(CMAKE_CXX_COMPILER_LAUNCHER ${_launcher})
  endif()
endif()

# No RPATH/RUNPATH in anything built or installed: every dependency is a Debian package whose
# libraries the loader finds in its default folders, and CMake's build RPATH ends in an empty
# entry (reserved for install-time rewriting) that makes the loader search the working
# directory, so a library planted there would run inside partasm (tests/security/check_rpath.sh).
set(CMAKE_SKIP_RPATH ON)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

if(PARTASM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")

# ---- dependencies: Debian 12 packages, scripts/install-deps.sh ----------------------------------
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(assimp 5 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
# libtorch (model/ only; imported targets must be visible to tests/ and bench/ too)
find_package(Torch REQUIRED)

include(partasm_helpers)

# ---- version with git hash, regenerated on every build (only rewritten when it changes) --------
set(PARTASM_GENERATED_DIR "${CMAKE_CURRENT_BINARY_DIR}/generated")
add_custom_target(partasm_version_file
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}
          -DOUTPUT=${PARTASM_GENERATED_DIR}/partasm_version.cpp -DVERSION=${PROJECT_VERSION}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/git_version.cmake
  BYPRODUCTS ${PARTASM_GENERATED_DIR}/partasm_version.cpp
  COMMENT "Stamping git hash")

if(PARTASM_FUZZ)
  # io/ and its fuzz targets only, all with ASan + UBSan and libFuzzer's coverage hooks.
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "PARTASM_FUZZ needs clang (CXX=clang++): libFuzzer is part of clang")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  add_subdirectory(io)
  add_subdirectory(tests/fuzz)
  return()
endif()

add_subdirectory(io)
set(PARTASM_LINKS_MPI OFF)  # set by pipeline/ when it links MPI (partasmConfig.cmake)
add_subdirectory(pipeline)
add_subdirectory(model)
add_subdirectory(cli)

if(PARTASM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PARTASM_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# ---- install + CMake package config: find_package(partasm) -> partasm::io etc. -----------------
include(CMakePackageConfigHelpers)
install(EXPORT partasmTargets NAMESPACE partasm:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/partasm)
configure_package_config_file(cmake/partasmConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/partasmConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/partasm)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/partasmConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/partasmConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/partasmConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/partasm)
