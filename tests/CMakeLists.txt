# One GoogleTest executable per source folder, from tests/<folder>/*_test.cpp (tests mirror the
# sources). Tests find their data through compile definitions, never the working directory:
#   PARTASM_TEST_DATA_DIR   tests/data
#   PARTASM_GOLDEN_DIR      tests/golden
#   PARTASM_SHARED_DIR      ../shared (may be absent: tests that need it skip)
#   PARTASM_EXECUTABLE      the partasm binary, for CLI tests
#   PARTASM_TOOLS_DIR       tools/ (node_modules/.bin/gltf-validator)
find_package(GTest REQUIRED)
include(GoogleTest)

set(PARTASM_TEST_DEFINITIONS
  PARTASM_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  PARTASM_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/golden"
  PARTASM_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
  PARTASM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PARTASM_EXECUTABLE="$<TARGET_FILE:partasm>"
  PARTASM_TOOLS_DIR="${PROJECT_SOURCE_DIR}/tools")

add_library(partasm_test_support STATIC support/test_support.cpp support/fixtures.cpp
            support/hostile_inputs.cpp)
target_include_directories(partasm_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(partasm_test_support PUBLIC partasm::io GTest::gtest
                      PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(partasm_test_support PUBLIC ${PARTASM_TEST_DEFINITIONS})

# partasm_test_folder(<folder> <library target> [LABEL <label>])  (default label: unit)
function(partasm_test_folder folder lib)
  cmake_parse_arguments(ARG "" "LABEL" "" ${ARGN})
  if(NOT ARG_LABEL)
    set(ARG_LABEL unit)
  endif()
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*_test.cpp")
  if(NOT srcs)
    return()
  endif()
  set(exe partasm_${folder}_tests)
  add_executable(${exe} ${srcs})
  target_link_libraries(${exe} PRIVATE ${lib} partasm_test_support GTest::gtest_main
                        nlohmann_json::nlohmann_json)
  add_dependencies(${exe} partasm partasm-torch)
  # Each test case is its own CTest test, labelled with the folder's label (unit by default;
  # golden and slow tests get their own executables and labels).
  gtest_discover_tests(${exe} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${ARG_LABEL}
                       TEST_LIST ${exe}_list)
endfunction()

partasm_test_folder(io partasm::io)
# The furniture-library tests write their .sh3f fixtures with libzip (tests/support/sh3f_fixture.h).
# The shard tests also write old-layout and crafted shards with the HDF5 C API.
find_package(HDF5 REQUIRED COMPONENTS C)
target_link_libraries(partasm_io_tests PRIVATE PkgConfig::PARTASM_LIBZIP hdf5::hdf5)
partasm_test_folder(pipeline partasm::pipeline)
target_link_libraries(partasm_pipeline_tests PRIVATE PkgConfig::PARTASM_LIBZIP)
# The small clouds' Chamfer kernel is checked bit for bit against a plain Eigen scan: the scan
# uncontracted too, as the kernel is (pipeline/CMakeLists.txt), whatever -march a build adds.
set_source_files_properties(pipeline/geometry/cloud_chamfer_test.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
partasm_test_folder(model partasm_train_torch)
target_link_libraries(partasm_model_tests PRIVATE partasm::engine)
partasm_test_folder(cli partasm::pipeline)
target_link_libraries(partasm_cli_tests PRIVATE PkgConfig::PARTASM_LIBZIP)
# Golden files (tests/golden/*_test.cpp + their expected outputs; PARTASM_UPDATE_GOLDEN=1
# regenerates them; docs/golden-tests.md).
partasm_test_folder(golden partasm::pipeline LABEL golden)

# cmake --install + find_package(partasm) from a separate project.
add_test(NAME Install.FindPackageConsumer
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/run.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(Install.FindPackageConsumer PROPERTIES LABELS install TIMEOUT 600)

# The include rules of docs/architecture.md, checked on the sources.
add_test(NAME Layering.IncludesFlowOneWay
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/layering/check_includes.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(Layering.IncludesFlowOneWay PROPERTIES LABELS unit)

# No empty or relative RPATH/RUNPATH entry in the built executables (the loader would search the
# working directory: a library planted in a data set's folder would run inside partasm).
add_test(NAME Security.NoRpathSearchesTheWorkingDirectory
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/security/check_rpath.sh ${PROJECT_BINARY_DIR})
set_tests_properties(Security.NoRpathSearchesTheWorkingDirectory PROPERTIES LABELS unit)
