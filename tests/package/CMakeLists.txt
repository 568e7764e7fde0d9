# An outside project that uses emadiag as a user would: find_package against an install prefix
# (tests/package/test_package.sh installs one and builds this against it).
cmake_minimum_required(VERSION 3.25)
project(emadiag_package_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(emadiag 0.1 REQUIRED)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE emadiag::workbench emadiag::datasets)
