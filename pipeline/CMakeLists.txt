# pipeline/: one static library per sub-folder, each linking only the third-party libraries it
# needs (docs/architecture.md "Folders and what may include what"):
#
#   partasm::pipeline_core  (root)       stage errors, durations, seeded random streams     io
#   partasm::geometry       geometry/    sampling, canonical frames, equivalence, contacts  Embree, CGAL, TBB
#   partasm::render         render/      offscreen rendering, contact sheets, image diff    EGL + GLES, stb
#   partasm::batch          batch/       batch driver, threads, MPI, preprocessing          TBB, MPI
#   partasm::assembly       assembly/    kits -> poses -> assembled models, scores          nanoflann
#   partasm::report         report/      eval report, scene diff
#   partasm::synth          synth/       synthetic furniture                                TBB
#
# partasm::pipeline is all of them (an interface target) for model/, cli/ and the tests.
find_package(embree 3 REQUIRED)
find_package(CGAL REQUIRED)
find_package(TBB REQUIRED GLOBAL)
# nanoflann (header-only, Debian libnanoflann-dev): k-d trees of assembly/score.cpp.
find_path(NANOFLANN_INCLUDE_DIR nanoflann.hpp REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(PARTASM_GL REQUIRED IMPORTED_TARGET egl glesv2)

set(_dir ${CMAKE_CURRENT_SOURCE_DIR})
partasm_library(pipeline_core FOLDER ${_dir} DEPS partasm::io)
partasm_library(geometry FOLDER ${_dir}/geometry DEPS partasm::pipeline_core
  PRIVATE_DEPS spdlog::spdlog embree CGAL::CGAL TBB::tbb)
# The small clouds' nearest-neighbour kernel is compiled once per instruction set
# (target_clones); without contraction every clone computes the same roundings (the AVX-512 one
# would fuse into FMAs), so retrieval's choices do not depend on the CPU.
set_source_files_properties(geometry/cloud_chamfer.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
# CGAL's PCA uses Eigen for its eigen decompositions (Eigen3::Eigen is already a public dep via io).
target_compile_definitions(partasm_geometry PRIVATE CGAL_EIGEN3_ENABLED)
partasm_library(render FOLDER ${_dir}/render DEPS partasm::io PRIVATE_DEPS spdlog::spdlog PkgConfig::PARTASM_GL)
partasm_library(batch FOLDER ${_dir}/batch DEPS partasm::geometry
  PRIVATE_DEPS spdlog::spdlog fmt::fmt nlohmann_json::nlohmann_json TBB::tbb)
partasm_library(assembly FOLDER ${_dir}/assembly DEPS partasm::geometry partasm::render partasm::batch
  PRIVATE_DEPS spdlog::spdlog fmt::fmt nlohmann_json::nlohmann_json TBB::tbb)
target_include_directories(partasm_assembly SYSTEM PRIVATE ${NANOFLANN_INCLUDE_DIR})
partasm_library(report FOLDER ${_dir}/report DEPS partasm::assembly partasm::render
  PRIVATE_DEPS fmt::fmt nlohmann_json::nlohmann_json)
partasm_library(synth FOLDER ${_dir}/synth DEPS partasm::pipeline_core
  PRIVATE_DEPS spdlog::spdlog nlohmann_json::nlohmann_json TBB::tbb)

add_library(partasm_pipeline INTERFACE)
add_library(partasm::pipeline ALIAS partasm_pipeline)
set_target_properties(partasm_pipeline PROPERTIES EXPORT_NAME pipeline)
target_link_libraries(partasm_pipeline INTERFACE partasm::pipeline_core partasm::geometry partasm::render
  partasm::batch partasm::assembly partasm::report partasm::synth)
install(TARGETS partasm_pipeline EXPORT partasmTargets)

# MPI for the batch driver (batch/distributed.cpp), when built with it.
if(PARTASM_WITH_MPI)
  find_package(MPI COMPONENTS C)
  if(MPI_C_FOUND)
    target_link_libraries(partasm_batch PRIVATE MPI::MPI_C)
    target_compile_definitions(partasm_batch PRIVATE PARTASM_HAVE_MPI=1)
    # partasmConfig.cmake then looks MPI up for users of the installed static library.
    set(PARTASM_LINKS_MPI ON PARENT_SCOPE)
  else()
    message(STATUS "partasm: Open MPI not found, building without MPI (PARTASM_WITH_MPI)")
  endif()
endif()
