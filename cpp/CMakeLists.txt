# tampbt's C++ side: the header-only trajectory decoder (target tampbt::trajectory), its test
# driver, and the example that ticks a generated main.xml in BehaviorTree.CPP 4.
#   cmake -S cpp -B build/cpp [-DCMAKE_PREFIX_PATH=<BehaviorTree.CPP install prefix>]
#   cmake --build build/cpp
# Without BehaviorTree.CPP only the decoder and its test driver are built. Added to another
# project with add_subdirectory(), it defines the target tampbt::trajectory only.
# (tools/btcpp_check/build_example.sh compiles the example without CMake, for the tests.)
cmake_minimum_required(VERSION 3.16)
project(tampbt_cpp LANGUAGES CXX)

add_library(tampbt_trajectory INTERFACE)
add_library(tampbt::trajectory ALIAS tampbt_trajectory)
target_include_directories(tampbt_trajectory INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_features(tampbt_trajectory INTERFACE cxx_std_17)

# the programs only when this is the top project (not through add_subdirectory)
if(NOT CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  return()
endif()

# the decoder alone, without BehaviorTree.CPP even when it is installed
add_executable(tampbt_decode_tool tests/decode_tool.cpp)
target_link_libraries(tampbt_decode_tool PRIVATE tampbt::trajectory)
target_compile_definitions(tampbt_decode_tool PRIVATE TAMPBT_NO_BTCPP)

find_package(behaviortree_cpp QUIET)
if(behaviortree_cpp_FOUND)
  add_executable(tick_main_xml examples/tick_main_xml.cpp)
  target_link_libraries(tick_main_xml PRIVATE tampbt::trajectory BT::behaviortree_cpp)
else()
  message(STATUS "BehaviorTree.CPP not found: tick_main_xml is not built "
                 "(set CMAKE_PREFIX_PATH to its install prefix)")
endif()
