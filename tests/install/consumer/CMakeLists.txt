# A project outside lcagent that uses an installed one (tests/install/check_install.sh builds it).
cmake_minimum_required(VERSION 3.25)
project(lcagent_consumer LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(lcagent 0.1 REQUIRED)
add_executable(lcagent_consumer main.cc)
target_link_libraries(lcagent_consumer PRIVATE lcagent::env)
