# partasm_pipeline: geometry stages, rendering, batch driver. Embree, CGAL, EGL, TBB, MPI live only here.
find_package(PkgConfig REQUIRED)
pkg_check_modules(PARTASM_GL REQUIRED IMPORTED_TARGET egl glesv2)
partasm_library(pipeline DEPS partasm::io PRIVATE_DEPS spdlog::spdlog fmt::fmt nlohmann_json::nlohmann_json
  PkgConfig::PARTASM_GL)
