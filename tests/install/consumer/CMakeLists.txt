# A project outside the tree that uses an installed partasm through find_package.
cmake_minimum_required(VERSION 3.25)
project(partasm_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(partasm REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE partasm::io)
