# partasm_io: scene types, formats, datasets, model files. assimp, HDF5 and stb live only here.
find_package(HDF5 REQUIRED COMPONENTS C)            # dataset shards (io/dataset.cpp)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)    # SHA-256 shard checksums (io/dataset.cpp)
# Furniture libraries read in memory (io/sh3f_library.cpp). Through pkg-config: Debian 12's
# libzip-config.cmake names the zipcmp/zipmerge/ziptool executables of another package and fails
# without them.
find_package(PkgConfig REQUIRED)
pkg_check_modules(PARTASM_LIBZIP REQUIRED IMPORTED_TARGET GLOBAL libzip)
partasm_library(io
  DEPS Eigen3::Eigen
  PRIVATE_DEPS assimp::assimp nlohmann_json::nlohmann_json spdlog::spdlog fmt::fmt
               hdf5::hdf5 OpenSSL::Crypto PkgConfig::PARTASM_LIBZIP)
target_sources(partasm_io PRIVATE ${PARTASM_GENERATED_DIR}/partasm_version.cpp)
add_dependencies(partasm_io partasm_version_file)
