# model/: two libraries (docs/architecture.md "Two executables"):
#
#   partasm::engine  engine/  the torch-free inference engine, the model-file reader, the model
#                             config, part order, matching, the engine's pose provider.
#                             OpenBLAS (dlopen) + TBB; no libtorch, so the `partasm` executable
#                             links only this.
#   partasm::train   train/   networks, losses, training, evaluation and the libtorch pose
#                             provider. libtorch lives only here.

# ---- engine ----------------------------------------------------------------------------------------
# OpenBLAS is loaded at run time (engine/blas.h: dlopen libopenblas.so.0, so that it can be told
# its kernels first); the build only checks that it is there.
find_library(PARTASM_OPENBLAS_LIBRARY NAMES openblas)
if(NOT PARTASM_OPENBLAS_LIBRARY)
  message(FATAL_ERROR "partasm: OpenBLAS not found (libopenblas-dev; scripts/install-deps.sh)")
endif()
find_package(TBB REQUIRED)
partasm_library(engine FOLDER ${CMAKE_CURRENT_SOURCE_DIR}/engine
  DEPS partasm::pipeline nlohmann_json::nlohmann_json PRIVATE_DEPS fmt::fmt TBB::tbb ${CMAKE_DL_LIBS})

# ---- train -----------------------------------------------------------------------------------------
# Debian's libtorch-dev (CPU, or a CUDA build of libtorch found the same way).
# find_package(Torch) is in the top-level CMakeLists.txt (its targets are needed by tests/, bench/).
partasm_library(train FOLDER ${CMAKE_CURRENT_SOURCE_DIR}/train
  DEPS partasm::engine nlohmann_json::nlohmann_json
  PRIVATE_DEPS spdlog::spdlog fmt::fmt ${TORCH_LIBRARIES})
# libtorch's headers cost ~40 s per translation unit; one precompiled header makes the train
# sources cheaper to rebuild. The torch-free ones skip it.
target_precompile_headers(partasm_train PRIVATE <torch/torch.h>)
set_source_files_properties(train/train_options.cpp train/augment.cpp PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
# Debian's libtorch runs at::parallel_for on OpenMP (ATen/Config.h: AT_PARALLEL_OPENMP), and that
# template is expanded in the caller: compiled without -fopenmp its `#pragma omp parallel` is
# ignored and the loop runs on one thread (model/train/chamfer.cpp's nearest neighbours did, at
# any --threads). The same libgomp as libtorch's.
find_package(OpenMP REQUIRED COMPONENTS CXX)
target_link_libraries(partasm_train PRIVATE OpenMP::OpenMP_CXX)
# The nearest-neighbour kernel is compiled once per instruction set (target_clones); without
# contraction every clone computes the same roundings (the AVX-512 one would fuse into FMAs), so
# the nearest indices, and training, do not depend on the CPU.
set_source_files_properties(train/chamfer.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
# Torch's headers are not warning-clean under -Wextra.
target_compile_options(partasm_train PRIVATE -Wno-unused-parameter -Wno-sign-compare)

# c10d's ProcessGroupGloo is compiled into Debian's libtorch_cpu, but its headers include gloo's
# (libgloo-dev). Without them distributed training is off (WORLD_SIZE > 1 is refused).
find_path(PARTASM_GLOO_INCLUDE_DIR gloo/config.h)
if(PARTASM_GLOO_INCLUDE_DIR)
  target_compile_definitions(partasm_train PRIVATE PARTASM_HAVE_GLOO=1)
  message(STATUS "partasm: distributed training through c10d gloo")
else()
  message(STATUS "partasm: gloo headers not found (libgloo-dev): distributed training disabled")
endif()

# For tests/model and bench/: the torch headers and libraries (model/train/*.h include torch).
add_library(partasm_train_torch INTERFACE)
target_link_libraries(partasm_train_torch INTERFACE partasm::train ${TORCH_LIBRARIES})
