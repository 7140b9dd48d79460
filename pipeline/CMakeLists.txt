# partasm_pipeline: geometry stages, rendering, batch driver. Embree, CGAL, EGL, TBB, MPI live only here.
find_package(TBB REQUIRED GLOBAL)
partasm_library(pipeline DEPS partasm::io PRIVATE_DEPS spdlog::spdlog fmt::fmt nlohmann_json::nlohmann_json TBB::tbb)
