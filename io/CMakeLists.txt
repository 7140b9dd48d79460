# partasm_io: scene types, formats, datasets, model files. assimp, HDF5 and stb live only here.
find_package(HDF5 REQUIRED COMPONENTS C)            # dataset shards (io/dataset.cpp)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)    # SHA-256 shard checksums (io/dataset.cpp)
partasm_library(io
  DEPS Eigen3::Eigen
  PRIVATE_DEPS assimp::assimp nlohmann_json::nlohmann_json spdlog::spdlog fmt::fmt
               hdf5::hdf5 OpenSSL::Crypto)
target_sources(partasm_io PRIVATE ${PARTASM_GENERATED_DIR}/partasm_version.cpp)
add_dependencies(partasm_io partasm_version_file)
