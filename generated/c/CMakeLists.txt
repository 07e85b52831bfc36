# CMake build of the pipeclamp C library (pipeclamp_derive 0.2.0, design "<reference design>").
# Generated from derive/templates/CMakeLists.txt.j2; do not edit.
cmake_minimum_required(VERSION 3.10)
project(pipeclamp C)

set(CMAKE_C_STANDARD 99)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

set(PIPECLAMP_SOURCES pipeclamp.c pipeclamp_planner.c pipeclamp_drive.c pipeclamp_sweep.c pipeclamp_kernels.c)

add_library(pipeclamp_static STATIC ${PIPECLAMP_SOURCES})
set_target_properties(pipeclamp_static PROPERTIES OUTPUT_NAME pipeclamp)
add_library(pipeclamp SHARED ${PIPECLAMP_SOURCES})
foreach(target pipeclamp pipeclamp_static)
  target_include_directories(${target} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE -Wall -Wextra)
  endif()
  if(UNIX)
    target_link_libraries(${target} PUBLIC m)
  endif()
endforeach()

add_executable(pipeclamp_example example.c)
target_link_libraries(pipeclamp_example pipeclamp_static)
add_executable(pipeclamp_example_drive example_drive.c)
target_link_libraries(pipeclamp_example_drive pipeclamp_static)
