# libFuzzer targets (configured only with -DPARTASM_FUZZ=ON and clang; scripts/fuzz.sh): one
# executable per tests/fuzz/*_fuzz.cpp, linked with io/ built with ASan + UBSan + the fuzzer's
# coverage instrumentation. Seed corpora: tests/fuzz/corpus/<target>; inputs that once crashed:
# tests/fuzz/regressions/<target> (docs/architecture.md "Fuzzing").
file(GLOB fuzz_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cpp)
foreach(src ${fuzz_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE partasm::io nlohmann_json::nlohmann_json fmt::fmt)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
# model.json's architecture reader lives in the engine; the fuzzer needs only that file of it.
target_sources(model_file_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/model/engine/model_config.cpp)
# The template library reader and its matching (the engine files it needs, no TBB or BLAS), and
# the list of axis turns its orientation tries.
target_sources(templates_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/model/engine/template_library.cpp
               ${PROJECT_SOURCE_DIR}/model/engine/matching.cpp
               ${PROJECT_SOURCE_DIR}/model/engine/model_file.cpp
               ${PROJECT_SOURCE_DIR}/model/engine/model_config.cpp
               ${PROJECT_SOURCE_DIR}/pipeline/geometry/axis_rotations.cpp
               ${PROJECT_SOURCE_DIR}/pipeline/geometry/cloud_chamfer.cpp)
