# partasm_pipeline: geometry stages, rendering, batch driver. Embree, CGAL, EGL, TBB, MPI live only here.
find_package(embree 3 REQUIRED)
find_package(CGAL REQUIRED)
find_package(TBB REQUIRED GLOBAL)
# nanoflann (header-only, Debian libnanoflann-dev): k-d trees of assembly_score.cpp.
find_path(NANOFLANN_INCLUDE_DIR nanoflann.hpp REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(PARTASM_GL REQUIRED IMPORTED_TARGET egl glesv2)
partasm_library(pipeline DEPS partasm::io PRIVATE_DEPS spdlog::spdlog fmt::fmt nlohmann_json::nlohmann_json
  embree CGAL::CGAL TBB::tbb PkgConfig::PARTASM_GL)
# CGAL's PCA uses Eigen for its eigen decompositions (Eigen3::Eigen is already a public dep via io).
target_compile_definitions(partasm_pipeline PRIVATE CGAL_EIGEN3_ENABLED)
target_include_directories(partasm_pipeline SYSTEM PRIVATE ${NANOFLANN_INCLUDE_DIR})
# MPI for the batch driver (pipeline/distributed.cpp), when built with it.
if(PARTASM_WITH_MPI)
  find_package(MPI COMPONENTS C)
  if(MPI_C_FOUND)
    target_link_libraries(partasm_pipeline PRIVATE MPI::MPI_C)
    target_compile_definitions(partasm_pipeline PRIVATE PARTASM_HAVE_MPI=1)
    # partasmConfig.cmake then looks MPI up for users of the installed static library.
    set(PARTASM_LINKS_MPI ON PARENT_SCOPE)
  else()
    message(STATUS "partasm: Open MPI not found, building without MPI (PARTASM_WITH_MPI)")
  endif()
endif()
