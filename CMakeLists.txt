cmake_minimum_required(VERSION 3.22)
project(sdem VERSION 0.1.0 LANGUAGES CXX)

# Release by default: the engine is only useful optimised.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SDEM_NATIVE "Optimise for this machine's CPU (-march=native)" ON)
option(SDEM_BUILD_TESTS "Build the Catch2 test suite" ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_path(RANDOM123_INCLUDE_DIR Random123/philox.h REQUIRED)

add_library(sdem_warnings INTERFACE)
target_compile_options(sdem_warnings INTERFACE -Wall -Wextra -Wpedantic
  # 32-byte vector types in inline functions of one build: the ABI note does not apply.
  -Wno-psabi)
if(SDEM_NATIVE)
  target_compile_options(sdem_warnings INTERFACE -march=native)
endif()
# Results must not depend on how the compiler contracts a*b+c: keep IEEE semantics explicit.
target_compile_options(sdem_warnings INTERFACE -ffp-contract=off -fno-math-errno)

# ---- engine: the DEM engine, Eigen in its public API only -----------------------------------
file(GLOB_RECURSE SDEM_ENGINE_SOURCES CONFIGURE_DEPENDS engine/*.cpp)
add_library(sdem_engine STATIC ${SDEM_ENGINE_SOURCES})
target_include_directories(sdem_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sdem_engine PUBLIC Eigen3::Eigen PRIVATE TBB::tbb sdem_warnings)
target_include_directories(sdem_engine PRIVATE ${Boost_INCLUDE_DIRS})

# ---- ensemble: readers, runners, store, statistics, command line ----------------------------
file(GLOB_RECURSE SDEM_ENSEMBLE_SOURCES CONFIGURE_DEPENDS ensemble/*.cpp)
list(FILTER SDEM_ENSEMBLE_SOURCES EXCLUDE REGEX ".*/cli/main\\.cpp$")
add_library(sdem_ensemble STATIC ${SDEM_ENSEMBLE_SOURCES})
target_include_directories(sdem_ensemble PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${RANDOM123_INCLUDE_DIR}
                                                ${Boost_INCLUDE_DIRS})
target_link_libraries(sdem_ensemble PUBLIC sdem_engine nlohmann_json::nlohmann_json CLI11::CLI11
                                           SQLite::SQLite3 TBB::tbb PRIVATE sdem_warnings)
target_compile_definitions(sdem_ensemble PUBLIC SDEM_VERSION="${PROJECT_VERSION}")

add_executable(sdem ensemble/cli/main.cpp)
target_link_libraries(sdem PRIVATE sdem_ensemble sdem_warnings)

# ---- benchmarks (built, not run by the test suite) ------------------------------------------
file(GLOB SDEM_BENCH_SOURCES CONFIGURE_DEPENDS bench/*.cpp)
foreach(src ${SDEM_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE sdem_ensemble sdem_warnings)
endforeach()

# ---- tests ----------------------------------------------------------------------------------
if(SDEM_BUILD_TESTS)
  find_package(Catch2 2 REQUIRED)
  include(CTest)
  include(Catch)
  file(GLOB_RECURSE SDEM_TEST_SOURCES CONFIGURE_DEPENDS tests/*.cpp)
  add_executable(sdem_tests ${SDEM_TEST_SOURCES})
  target_link_libraries(sdem_tests PRIVATE sdem_ensemble Catch2::Catch2 TBB::tbb sdem_warnings)
  target_compile_definitions(sdem_tests PRIVATE SDEM_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/tests/data"
                                                SDEM_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
                                                SDEM_BINARY="$<TARGET_FILE:sdem>")
  add_dependencies(sdem_tests sdem)
  catch_discover_tests(sdem_tests)
endif()
