# Two executables from one set of thin cmd_<verb>.cpp files around main.cpp
# (docs/architecture.md "Two executables"):
#   partasm        no libtorch: every command, assemble through the torch-free engine
#                  (partasm::engine); train and eval are forwarded to partasm-torch.
#   partasm-torch  the full CLI on libtorch (partasm::train), PARTASM_WITH_TORCH defined.
file(GLOB cli_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
set(torch_only cmd_train.cpp cmd_eval.cpp)
set(per_binary main.cpp runtime.cpp cmd_assemble.cpp)
set(lite_only torch_forwarding.cpp)
set(common_sources ${cli_sources})
foreach(f ${torch_only} ${per_binary} ${lite_only})
  list(REMOVE_ITEM common_sources "${CMAKE_CURRENT_SOURCE_DIR}/${f}")
endforeach()

# The commands both executables share, compiled once.
add_library(partasm_cli_common OBJECT ${common_sources})
target_include_directories(partasm_cli_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(partasm_cli_common PUBLIC partasm::pipeline CLI11::CLI11 spdlog::spdlog fmt::fmt
                      nlohmann_json::nlohmann_json)
target_compile_options(partasm_cli_common PRIVATE -Wall -Wextra -Wno-unused-parameter)

add_executable(partasm ${per_binary} ${lite_only})
target_link_libraries(partasm PRIVATE partasm_cli_common partasm::engine)
add_executable(partasm-torch ${per_binary} ${torch_only})
target_compile_definitions(partasm-torch PRIVATE PARTASM_WITH_TORCH=1)
target_link_libraries(partasm-torch PRIVATE partasm_cli_common partasm::train)
foreach(exe partasm partasm-torch)
  target_compile_options(${exe} PRIVATE -Wall -Wextra -Wno-unused-parameter)
  set_target_properties(${exe} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
endforeach()
install(TARGETS partasm partasm-torch RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The bundled default model (docs/assembly.md "The default model"): <prefix>/share/partasm/models.
if(EXISTS ${PROJECT_SOURCE_DIR}/assets/models)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/assets/models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/partasm/models)
endif()
