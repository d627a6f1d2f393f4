# A robot project that uses the installed orient package, as the README tells it to.
cmake_minimum_required(VERSION 3.16)
project(orient_consumer LANGUAGES CXX)
find_package(orient REQUIRED)
add_executable(orient_consumer main.cpp)
target_link_libraries(orient_consumer PRIVATE orient::orient)
