# tribosim: NSCD thermo-mechanical DEM for dry sliding contacts.
cmake_minimum_required(VERSION 3.25)
# C is enabled because CMake 3.25's FindHDF5 (COMPONENTS C) runs a C try-compile.
project(tribosim VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(TRIBOSIM_NATIVE "Generate code for the host CPU (-march=native)" OFF)
option(TRIBOSIM_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(TRIBOSIM_WERROR "Treat warnings as errors" OFF)
option(TRIBOSIM_TESTS "Build the tests" ON)
option(TRIBOSIM_BENCH "Build the benchmarks (needs Google Benchmark)" ON)

set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
add_compile_options(-Wall -Wextra -Wpedantic)
if(TRIBOSIM_WERROR)
  add_compile_options(-Werror)
endif()
if(TRIBOSIM_NATIVE)
  add_compile_options(-march=native)
endif()
if(TRIBOSIM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)

set(TRIBO_BUILD_ID "${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION} ${CMAKE_BUILD_TYPE}")
if(TRIBOSIM_NATIVE)
  string(APPEND TRIBO_BUILD_ID " native")
endif()
if(TRIBOSIM_SANITIZE)
  string(APPEND TRIBO_BUILD_ID " sanitize")
endif()
configure_file(core/version.hpp.in ${CMAKE_BINARY_DIR}/generated/tribo/version.hpp @ONLY)

# core: the physics. Knows only Eigen and the standard library (with its threads).
find_package(Threads REQUIRED)
file(GLOB TRIBO_CORE_SOURCES CONFIGURE_DEPENDS core/*.cpp)
add_library(tribo_core STATIC ${TRIBO_CORE_SOURCES})
target_include_directories(tribo_core PUBLIC ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(tribo_core PUBLIC Eigen3::Eigen Threads::Threads)

# io: decks into scenes, states into files.
file(GLOB TRIBO_IO_SOURCES CONFIGURE_DEPENDS io/*.cpp)
add_library(tribo_io STATIC ${TRIBO_IO_SOURCES})
target_link_libraries(tribo_io PUBLIC tribo_core yaml-cpp hdf5::hdf5)

# app: the command line.
file(GLOB TRIBO_APP_SOURCES CONFIGURE_DEPENDS app/*.cpp)
list(REMOVE_ITEM TRIBO_APP_SOURCES ${CMAKE_SOURCE_DIR}/app/main.cpp)
add_library(tribo_app STATIC ${TRIBO_APP_SOURCES})
target_link_libraries(tribo_app PUBLIC tribo_io CLI11::CLI11)
add_executable(tribosim app/main.cpp)
target_link_libraries(tribosim PRIVATE tribo_app)

# Install: cmake --install BUILD --prefix PREFIX (scripts/install does it) puts on PREFIX/bin tribosim and the
# Python tools (tribosim-overview, -campaign, -figures, -check-xdmf, -paraview: wrappers of the scripts in
# PREFIX/lib/tribosim/python, beside the tribosim package they import), the decks in PREFIX/share/tribosim.
include(GNUInstallDirs)
install(TARGETS tribosim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
set(TRIBO_PYTHON_DIR lib/tribosim/python)
install(DIRECTORY scripts/tribosim DESTINATION ${TRIBO_PYTHON_DIR} FILES_MATCHING PATTERN "*.py"
        PATTERN "__pycache__" EXCLUDE)
set(TRIBO_TOOLS overview:run_overview.py campaign:campaign figures:campaign_figures.py check-xdmf:check_xdmf.py
    paraview:paraview_view.py)
foreach(tool IN LISTS TRIBO_TOOLS)
  string(REPLACE ":" ";" parts ${tool})
  list(GET parts 0 name)
  list(GET parts 1 script)
  install(PROGRAMS scripts/${script} DESTINATION ${TRIBO_PYTHON_DIR})
  # (a wrapper, not a link: the script finds its package beside its own path)
  file(WRITE ${CMAKE_BINARY_DIR}/wrappers/tribosim-${name}
       "#!/bin/sh\n# tribosim's ${script}, installed in ../${TRIBO_PYTHON_DIR}\n"
       "exec \"$(dirname \"$(readlink -f \"$0\")\")/../${TRIBO_PYTHON_DIR}/${script}\" \"$@\"\n")
  install(PROGRAMS ${CMAKE_BINARY_DIR}/wrappers/tribosim-${name} DESTINATION ${CMAKE_INSTALL_BINDIR})
endforeach()
install(PROGRAMS scripts/campaign-point DESTINATION ${TRIBO_PYTHON_DIR})
install(DIRECTORY decks/ DESTINATION ${CMAKE_INSTALL_DATADIR}/tribosim/decks)
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})

if(TRIBOSIM_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TRIBOSIM_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(tests/bench)
  else()
    message(STATUS "Google Benchmark not found: benchmarks not built")
  endif()
endif()
