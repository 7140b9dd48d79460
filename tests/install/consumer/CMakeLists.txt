# A project outside the tree that uses an installed partasm through find_package.
# -DPARTASM_COMPONENTS="io": ask for those components only, and check that the libraries the
# other components need (libtorch, CGAL, Embree, TBB) were not looked up.
cmake_minimum_required(VERSION 3.25)
project(partasm_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(PARTASM_COMPONENTS "" CACHE STRING "components to ask for (empty: all)")
if(PARTASM_COMPONENTS)
  find_package(partasm REQUIRED COMPONENTS ${PARTASM_COMPONENTS})
  foreach(t torch CGAL::CGAL embree TBB::tbb)
    if(TARGET ${t})
      message(FATAL_ERROR "find_package(partasm COMPONENTS ${PARTASM_COMPONENTS}) looked up ${t}")
    endif()
  endforeach()
else()
  find_package(partasm REQUIRED)
endif()
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE partasm::io)
# With every component, the libtorch layer links too (its own dependencies, OpenMP among them,
# come from partasmConfig.cmake).
if(NOT PARTASM_COMPONENTS)  # every component found: partasm::train is usable
  add_executable(consumer_train main.cpp)
  target_link_libraries(consumer_train PRIVATE partasm::io partasm::train)
endif()
