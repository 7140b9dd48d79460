# partasm_model: network, losses, training, evaluation, assembly. libtorch lives only here.
partasm_library(model DEPS partasm::pipeline PRIVATE_DEPS spdlog::spdlog fmt::fmt nlohmann_json::nlohmann_json)
