# partasm_model: network, losses, training, evaluation, assembly. libtorch lives only here.
# Debian's libtorch-dev (CPU, or a CUDA build of libtorch found the same way).
# find_package(Torch) is in the top-level CMakeLists.txt (its targets are needed by tests/, bench/).
partasm_library(model DEPS partasm::pipeline PRIVATE_DEPS spdlog::spdlog fmt::fmt nlohmann_json::nlohmann_json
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
set_source_files_properties(matching.cpp model_config.cpp train_options.cpp PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
