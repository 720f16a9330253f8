# A project outside the tree that uses the installed asymtre package, as a user would.
cmake_minimum_required(VERSION 3.25)
project(asymtre_consumer LANGUAGES CXX)

find_package(asymtre 0.1 REQUIRED)

add_executable(asymtre_consumer main.cpp)
target_link_libraries(asymtre_consumer PRIVATE asymtre::core asymtre::centralized asymtre::compare)
