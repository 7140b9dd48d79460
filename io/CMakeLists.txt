# partasm_io: scene types, formats, datasets, model files. assimp, HDF5 and stb live only here.
partasm_library(io
  DEPS Eigen3::Eigen
  PRIVATE_DEPS assimp::assimp nlohmann_json::nlohmann_json spdlog::spdlog fmt::fmt)
target_sources(partasm_io PRIVATE ${PARTASM_GENERATED_DIR}/partasm_version.cpp)
add_dependencies(partasm_io partasm_version_file)
