# partasm_model: network, losses, training, evaluation, assembly. libtorch lives only here.
# Debian's libtorch-dev (CPU); its c10d headers need libgloo-dev (scripts/install-deps.sh).
find_package(Torch REQUIRED)
partasm_library(model DEPS partasm::pipeline PRIVATE_DEPS spdlog::spdlog fmt::fmt nlohmann_json::nlohmann_json
  ${TORCH_LIBRARIES})
# libtorch's headers cost ~40 s per translation unit; one precompiled header makes the model
# sources cheap to rebuild.
target_precompile_headers(partasm_model PRIVATE <torch/torch.h>)
# Torch's headers are not warning-clean under -Wextra.
target_compile_options(partasm_model PRIVATE -Wno-unused-parameter -Wno-sign-compare)

# For tests/model and bench/: the torch headers and libraries (model/nn.h includes torch).
add_library(partasm_model_torch INTERFACE)
target_link_libraries(partasm_model_torch INTERFACE partasm::model ${TORCH_LIBRARIES})
