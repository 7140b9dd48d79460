# partasm_pipeline: geometry stages, rendering, batch driver. Embree, CGAL, EGL, TBB, MPI live only here.
partasm_library(pipeline DEPS partasm::io PRIVATE_DEPS spdlog::spdlog fmt::fmt nlohmann_json::nlohmann_json)
# Batch driver (pipeline/batch.cpp): TBB; MPI (pipeline/distributed.cpp) when built with it.
find_package(TBB REQUIRED)
target_link_libraries(partasm_pipeline PRIVATE TBB::tbb)
if(PARTASM_WITH_MPI)
  find_package(MPI COMPONENTS C)
  if(MPI_C_FOUND)
    target_link_libraries(partasm_pipeline PRIVATE MPI::MPI_C)
    target_compile_definitions(partasm_pipeline PRIVATE PARTASM_HAVE_MPI=1)
  else()
    message(STATUS "partasm: Open MPI not found, building without MPI (PARTASM_WITH_MPI)")
  endif()
endif()
