# partasm_library(NAME <folder> DEPS <public targets...> PRIVATE_DEPS <targets...> [EXCLUDE <files...>])
#
# One static library per source folder, from every .cpp in it (and its subfolders), with the
# repository root as include root ("io/scene.h"), an alias partasm::<folder>, installed
# together with the folder's headers. EXCLUDE: source file names (relative to the folder) that
# another target of the folder builds.
function(partasm_library folder)
  cmake_parse_arguments(ARG "" "" "DEPS;PRIVATE_DEPS;EXCLUDE" ${ARGN})
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
  foreach(x ${ARG_EXCLUDE})
    list(REMOVE_ITEM sources "${CMAKE_CURRENT_SOURCE_DIR}/${x}")
  endforeach()
  file(GLOB_RECURSE headers CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.h")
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
