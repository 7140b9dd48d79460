# partasm_library(<name> [FOLDER <dir>] DEPS <public targets...> PRIVATE_DEPS <targets...>)
#
# One static library per source folder (docs/architecture.md), from the .cpp files directly in
# FOLDER (default: the current source folder; subfolders are libraries of their own), with the
# repository root as include root ("io/scene.h"), a target partasm_<name> with the alias
# partasm::<name>, installed together with the folder's headers.
function(partasm_library folder)
  cmake_parse_arguments(ARG "" "FOLDER" "DEPS;PRIVATE_DEPS" ${ARGN})
  if(NOT ARG_FOLDER)
    set(ARG_FOLDER "${CMAKE_CURRENT_SOURCE_DIR}")
  endif()
  file(GLOB sources CONFIGURE_DEPENDS "${ARG_FOLDER}/*.cpp")
  file(GLOB headers CONFIGURE_DEPENDS "${ARG_FOLDER}/*.h")
  set(target partasm_${folder})
  if(NOT sources)
    # A folder whose first sources have not landed yet: an interface target keeps the
    # cli -> model -> pipeline -> io chain linkable.
    add_library(${target} INTERFACE)
    add_library(partasm::${folder} ALIAS ${target})
    set_target_properties(${target} PROPERTIES EXPORT_NAME ${folder})
    target_include_directories(${target} INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/partasm>)
    target_link_libraries(${target} INTERFACE ${ARG_DEPS})
    install(TARGETS ${target} EXPORT partasmTargets)
    return()
  endif()
  add_library(${target} STATIC ${sources})
  add_library(partasm::${folder} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${folder})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/partasm>)
  target_link_libraries(${target} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wno-unused-parameter
    $<$<BOOL:${PARTASM_WARNINGS_AS_ERRORS}>:-Werror>)
  install(TARGETS ${target} EXPORT partasmTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  foreach(h ${headers})
    file(RELATIVE_PATH rel "${PROJECT_SOURCE_DIR}" "${h}")
    get_filename_component(dir "${rel}" DIRECTORY)
    install(FILES "${h}" DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/partasm/${dir})
  endforeach()
endfunction()
