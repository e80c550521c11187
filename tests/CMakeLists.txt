# All tests in one Catch2 executable; each TEST_CASE becomes a CTest test.
find_package(Catch2 REQUIRED)
include(Catch)
file(GLOB_RECURSE TRIBO_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER TRIBO_TEST_SOURCES EXCLUDE REGEX "/tests/bench/")  # the benchmarks are their own target
add_executable(tribo_tests ${TRIBO_TEST_SOURCES})
target_link_libraries(tribo_tests PRIVATE tribo_app Catch2::Catch2)
target_include_directories(tribo_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(tribo_tests PRIVATE
  TRIBO_SOURCE_DIR="${CMAKE_SOURCE_DIR}" TRIBO_BINARY_DIR="${CMAKE_BINARY_DIR}"
  TRIBOSIM_EXE="$<TARGET_FILE:tribosim>")
add_dependencies(tribo_tests tribosim)
# -w NoTests: a CTest test whose name matches no test case fails instead of passing empty (a ';' in a test
# name splits it into two CTest names that match nothing: test names must not contain ';').
catch_discover_tests(tribo_tests WORKING_DIRECTORY ${CMAKE_BINARY_DIR} EXTRA_ARGS -w NoTests PROPERTIES TIMEOUT 600)
# Catch2 v2's runner instantiates std::regex; GCC 12 at -O1 with sanitizers reports a false
# -Wmaybe-uninitialized inside libstdc++'s regex automaton (GCC PR 105562). Silence it for that file only.
set_source_files_properties(main.cpp PROPERTIES COMPILE_OPTIONS "-Wno-maybe-uninitialized")
# The Python package scripts/tribosim (tests/python, unittest; Debian's python3 with numpy and h5py), on tiny
# runs of this build's tribosim.
add_test(NAME "python: the tribosim package loads a run"
  COMMAND /usr/bin/python3 -m unittest -v tests.python.test_tribosim
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties("python: the tribosim package loads a run" PROPERTIES
  ENVIRONMENT "TRIBOSIM_EXE=$<TARGET_FILE:tribosim>;PYTHONPATH=${CMAKE_SOURCE_DIR}/scripts;PYTHONDONTWRITEBYTECODE=1"
  TIMEOUT 600)
# campaign.csv's windows (tribosim.manage) and scripts/campaign_figures.py's ensembles (--members, --table), on
# synthetic campaigns written by the test (no binary; matplotlib for the figures).
add_test(NAME "python: campaign.csv windows and campaign_figures ensembles"
  COMMAND /usr/bin/python3 -m unittest -v tests.python.test_campaign_figures
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties("python: campaign.csv windows and campaign_figures ensembles" PROPERTIES
  ENVIRONMENT "PYTHONPATH=${CMAKE_SOURCE_DIR}/scripts;PYTHONDONTWRITEBYTECODE=1"
  TIMEOUT 600)
# scripts/fretting_loop.py's cycles and loop energies, and run_overview.py's title of such a run while it runs, on
# synthetic fretting runs written by the test (no binary).
add_test(NAME "python: fretting loops and their energy"
  COMMAND /usr/bin/python3 -m unittest -v tests.python.test_fretting_loop
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties("python: fretting loops and their energy" PROPERTIES
  ENVIRONMENT "PYTHONPATH=${CMAKE_SOURCE_DIR}/scripts;PYTHONDONTWRITEBYTECODE=1"
  TIMEOUT 600)
# scripts/paraview_view.py under ParaView's pvbatch (tests/paraview, bash; skipped, 77, without pvbatch), on
# tiny runs of this build's tribosim.
add_test(NAME "paraview: pvbatch draws disks at their radius and the force chains"
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/paraview/test_paraview.sh)
set_tests_properties("paraview: pvbatch draws disks at their radius and the force chains" PROPERTIES
  ENVIRONMENT "TRIBOSIM_EXE=$<TARGET_FILE:tribosim>;TRIBO_SOURCE_DIR=${CMAKE_SOURCE_DIR}"
  SKIP_RETURN_CODE 77 TIMEOUT 600)
