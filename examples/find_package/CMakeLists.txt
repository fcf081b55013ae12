# A downstream project using an installed baton.
cmake_minimum_required(VERSION 3.22)
project(baton_consumer LANGUAGES CXX)
find_package(baton 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE baton::baton)
target_compile_definitions(consumer PRIVATE BATON_MODELS_DIR="${baton_MODELS_DIR}")
