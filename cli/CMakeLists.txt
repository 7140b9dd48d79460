# partasm: one thin cmd_<verb>.cpp per subcommand around main.cpp.
file(GLOB cli_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
add_executable(partasm ${cli_sources})
target_include_directories(partasm PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(partasm PRIVATE partasm::model CLI11::CLI11 spdlog::spdlog fmt::fmt
                      nlohmann_json::nlohmann_json)
target_compile_options(partasm PRIVATE -Wall -Wextra -Wno-unused-parameter)
set_target_properties(partasm PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
install(TARGETS partasm RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The bundled default model (docs/assembly.md "The default model"): <prefix>/share/partasm/models.
if(EXISTS ${PROJECT_SOURCE_DIR}/assets/models)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/assets/models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/partasm/models)
endif()
