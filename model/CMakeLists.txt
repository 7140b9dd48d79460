# partasm_model_engine: the torch-free inference engine (engine.h), the model-file reader, the
# model config and the engine's pose provider. OpenBLAS (cblas_sgemm, dlopen) + TBB; no libtorch, so
# the `partasm` executable links only this (docs/architecture.md "Two executables").
set(PARTASM_ENGINE_SOURCES blas.cpp engine.cpp engine_pose_provider.cpp model_config.cpp model_file_reader.cpp
  part_order.cpp)
# OpenBLAS is loaded at run time (model/blas.h: dlopen libopenblas.so.0, so that it can be told
# its kernels first); the build only checks that it is there.
find_library(PARTASM_OPENBLAS_LIBRARY NAMES openblas)
if(NOT PARTASM_OPENBLAS_LIBRARY)
  message(FATAL_ERROR "partasm: OpenBLAS not found (libopenblas-dev; scripts/install-deps.sh)")
endif()
find_package(TBB REQUIRED)
add_library(partasm_model_engine STATIC ${PARTASM_ENGINE_SOURCES})
add_library(partasm::model_engine ALIAS partasm_model_engine)
set_target_properties(partasm_model_engine PROPERTIES EXPORT_NAME model_engine)
target_include_directories(partasm_model_engine PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/partasm>)
target_link_libraries(partasm_model_engine PUBLIC partasm::pipeline nlohmann_json::nlohmann_json
  PRIVATE fmt::fmt TBB::tbb ${CMAKE_DL_LIBS})
target_compile_options(partasm_model_engine PRIVATE -Wall -Wextra -Wno-unused-parameter
  $<$<BOOL:${PARTASM_WARNINGS_AS_ERRORS}>:-Werror>)
install(TARGETS partasm_model_engine EXPORT partasmTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})

# partasm_model: network, losses, training, evaluation, assembly. libtorch lives only here.
# Debian's libtorch-dev (CPU, or a CUDA build of libtorch found the same way).
# find_package(Torch) is in the top-level CMakeLists.txt (its targets are needed by tests/, bench/).
partasm_library(model EXCLUDE ${PARTASM_ENGINE_SOURCES} DEPS partasm::pipeline partasm::model_engine PRIVATE_DEPS spdlog::spdlog fmt::fmt nlohmann_json::nlohmann_json
  ${TORCH_LIBRARIES})
# The public headers (assembly_model.h, metrics.h, train.h, model_config.h, matching.h) do not
# include torch; nlohmann_json is in their interface.
target_link_libraries(partasm_model PUBLIC nlohmann_json::nlohmann_json)
# libtorch's headers cost ~40 s per translation unit; one precompiled header makes the model
# sources cheaper to rebuild.
target_precompile_headers(partasm_model PRIVATE <torch/torch.h>)
# Torch's headers are not warning-clean under -Wextra.
target_compile_options(partasm_model PRIVATE -Wno-unused-parameter -Wno-sign-compare)

# c10d's ProcessGroupGloo is compiled into Debian's libtorch_cpu, but its headers include gloo's
# (libgloo-dev). Without them distributed training is off (WORLD_SIZE > 1 is refused).
find_path(PARTASM_GLOO_INCLUDE_DIR gloo/config.h)
if(PARTASM_GLOO_INCLUDE_DIR)
  target_compile_definitions(partasm_model PRIVATE PARTASM_HAVE_GLOO=1)
  message(STATUS "partasm: distributed training through c10d gloo")
else()
  message(STATUS "partasm: gloo headers not found (libgloo-dev): distributed training disabled")
endif()

# For tests/model and bench/: the torch headers and libraries (model/nn.h includes torch).
add_library(partasm_model_torch INTERFACE)
target_link_libraries(partasm_model_torch INTERFACE partasm::model ${TORCH_LIBRARIES})

# The torch-free sources skip the precompiled torch header.
set_source_files_properties(matching.cpp train_options.cpp PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
