# partasm_pipeline: geometry stages, rendering, batch driver. Embree, CGAL, EGL, TBB, MPI live only here.
find_package(embree 3 REQUIRED)
find_package(CGAL REQUIRED)
find_package(TBB REQUIRED GLOBAL)
find_package(PkgConfig REQUIRED)
pkg_check_modules(PARTASM_GL REQUIRED IMPORTED_TARGET egl glesv2)
partasm_library(pipeline DEPS partasm::io PRIVATE_DEPS spdlog::spdlog fmt::fmt nlohmann_json::nlohmann_json
  embree CGAL::CGAL TBB::tbb PkgConfig::PARTASM_GL)
# CGAL's PCA uses Eigen for its eigen decompositions (Eigen3::Eigen is already a public dep via io).
target_compile_definitions(partasm_pipeline PRIVATE CGAL_EIGEN3_ENABLED)
# MPI for the batch driver (pipeline/distributed.cpp), when built with it.
if(PARTASM_WITH_MPI)
  find_package(MPI COMPONENTS C)
  if(MPI_C_FOUND)
    target_link_libraries(partasm_pipeline PRIVATE MPI::MPI_C)
    target_compile_definitions(partasm_pipeline PRIVATE PARTASM_HAVE_MPI=1)
  else()
    message(STATUS "partasm: Open MPI not found, building without MPI (PARTASM_WITH_MPI)")
  endif()
endif()
