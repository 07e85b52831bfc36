# CMake build of the pipeclamp C library, version 0.1.0 (generator pipeclamp_derive 0.2.0, design "<reference design>").
# Generated from derive/templates/CMakeLists.txt.j2; do not edit. See README.md.
#   cmake -S . -B build && cmake --build build     the libraries and the examples
#   cd build && ctest                              run the examples
#   cmake --install build --prefix DIR             headers, libraries, pipeclamp.pc and the CMake package
# From another project: find_package(pipeclamp CONFIG REQUIRED), or add_subdirectory() of this folder, then
# target_link_libraries(app PRIVATE pipeclamp::pipeclamp) (the shared library; pipeclamp::pipeclamp_static
# the static one).
cmake_minimum_required(VERSION 3.10)
project(pipeclamp VERSION 0.1.0 LANGUAGES C)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  set(PIPECLAMP_TOP_LEVEL ON)
else()
  set(PIPECLAMP_TOP_LEVEL OFF)
endif()
option(PIPECLAMP_EXAMPLES "build the examples and their tests" ${PIPECLAMP_TOP_LEVEL})
option(PIPECLAMP_INSTALL "install rules for the headers, libraries, pipeclamp.pc and the CMake package" ON)

set(CMAKE_C_STANDARD 99)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(PIPECLAMP_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()

set(PIPECLAMP_SOURCES pipeclamp.c pipeclamp_planner.c pipeclamp_drive.c pipeclamp_sweep.c pipeclamp_kernels.c pipeclamp_kernels_hands.c)
set(PIPECLAMP_HEADERS pipeclamp.h pipeclamp_drive.h pipeclamp_sweep.h)

add_library(pipeclamp_static STATIC ${PIPECLAMP_SOURCES})
set_target_properties(pipeclamp_static PROPERTIES OUTPUT_NAME pipeclamp)
add_library(pipeclamp SHARED ${PIPECLAMP_SOURCES})
# libpipeclamp.so.0.1.0, its SONAME libpipeclamp.so.0, and the links libpipeclamp.so.0 and libpipeclamp.so
set_target_properties(pipeclamp PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 0)
# the names another project links to, the same after find_package(pipeclamp) and after add_subdirectory()
add_library(pipeclamp::pipeclamp ALIAS pipeclamp)
add_library(pipeclamp::pipeclamp_static ALIAS pipeclamp_static)
foreach(target pipeclamp pipeclamp_static)
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/pipeclamp>)
  if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE -Wall -Wextra)
  endif()
  if(UNIX)
    target_link_libraries(${target} PUBLIC m)
  endif()
endforeach()

if(PIPECLAMP_EXAMPLES)
  enable_testing()
  add_executable(pipeclamp_example example.c)
  target_link_libraries(pipeclamp_example pipeclamp_static)
  add_test(NAME example COMMAND pipeclamp_example)
  add_executable(pipeclamp_example_drive example_drive.c)
  target_link_libraries(pipeclamp_example_drive pipeclamp_static)
  add_test(NAME example_drive COMMAND pipeclamp_example_drive)
endif()

if(PIPECLAMP_INSTALL)
  set(PIPECLAMP_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/pipeclamp)
  install(TARGETS pipeclamp pipeclamp_static EXPORT pipeclampTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(FILES ${PIPECLAMP_HEADERS} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/pipeclamp)
  install(EXPORT pipeclampTargets NAMESPACE pipeclamp:: DESTINATION ${PIPECLAMP_CMAKE_DIR})
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/pipeclampConfig.cmake
    "# The pipeclamp C library: the imported targets pipeclamp::pipeclamp (shared) and pipeclamp::pipeclamp_static.\n"
    "include(\"\${CMAKE_CURRENT_LIST_DIR}/pipeclampTargets.cmake\")\n")
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/pipeclampConfigVersion.cmake
    VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/pipeclampConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/pipeclampConfigVersion.cmake
    DESTINATION ${PIPECLAMP_CMAKE_DIR})
  # pipeclamp.pc from pipeclamp.pc.in with the paths of the install prefix (also one given by cmake --install --prefix)
  install(CODE "
    set(PIPECLAMP_PREFIX \"\${CMAKE_INSTALL_PREFIX}\")
    set(PIPECLAMP_LIBDIR \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR}\")
    set(PIPECLAMP_INCLUDEDIR \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_INCLUDEDIR}/pipeclamp\")
    configure_file(\"${CMAKE_CURRENT_SOURCE_DIR}/pipeclamp.pc.in\" \"${CMAKE_CURRENT_BINARY_DIR}/pipeclamp.pc\" @ONLY)")
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/pipeclamp.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
endif()
