cmake_minimum_required(VERSION 3.18)
project(wetgrain VERSION 0.1.0 LANGUAGES CXX)

# wetgrain: discrete model of unsaturated granular soils (Gili & Alonso 2002).
# Dependencies are Debian packages; scripts/install-deps.sh installs them.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")

option(WETGRAIN_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(WETGRAIN_WERROR "Treat warnings as errors (scripts/test.sh and .ci/run turn it on)" OFF)

find_package(SUNDIALS 6.4 REQUIRED COMPONENTS cvode ida kinsol nvecserial sunmatrixsparse sunlinsolklu)
find_package(KLU REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Boost 1.70 REQUIRED COMPONENTS program_options)
find_package(Catch2 2 REQUIRED)

set(WETGRAIN_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(WETGRAIN_WERROR)
  list(APPEND WETGRAIN_WARNINGS -Werror)
endif()
if(WETGRAIN_SANITIZE)
  # GCC 12 reports a false -Wmaybe-uninitialized inside libstdc++'s <regex> (pulled in by Catch2)
  # when sanitizers instrument it; it is not in our code, so that one warning is off there.
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all
                      -Wno-maybe-uninitialized)
  add_link_options(-fsanitize=address,undefined)
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

file(GLOB_RECURSE WETGRAIN_CORE_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
list(FILTER WETGRAIN_CORE_SOURCES EXCLUDE REGEX "/src/app/")
add_library(wetgrain_core STATIC ${WETGRAIN_CORE_SOURCES})
target_include_directories(wetgrain_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_options(wetgrain_core PRIVATE ${WETGRAIN_WARNINGS})
# The solver libraries are the core's own business: no public header includes them, so they are
# PRIVATE (a program linking wetgrain_core gets them on its link line, not on its include path).
target_link_libraries(wetgrain_core PRIVATE Boost::program_options
  SUNDIALS::cvode SUNDIALS::ida SUNDIALS::kinsol SUNDIALS::nvecserial SUNDIALS::sunmatrixsparse SUNDIALS::sunlinsolklu KLU::KLU)

file(GLOB WETGRAIN_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/app/*.cpp)
add_executable(wetgrain ${WETGRAIN_APP_SOURCES})
target_compile_options(wetgrain PRIVATE ${WETGRAIN_WARNINGS})
target_link_libraries(wetgrain PRIVATE wetgrain_core Boost::program_options)
target_compile_definitions(wetgrain PRIVATE WETGRAIN_VERSION="${PROJECT_VERSION}")

enable_testing()
file(GLOB_RECURSE WETGRAIN_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/*.cpp)
add_executable(wetgrain_tests ${WETGRAIN_TEST_SOURCES})
target_compile_options(wetgrain_tests PRIVATE ${WETGRAIN_WARNINGS})
# Eigen is used by two tests only (dense reference solutions: the CVODE driver's tests and the quasi-static tangent's spectrum).
target_link_libraries(wetgrain_tests PRIVATE wetgrain_core Catch2::Catch2 Eigen3::Eigen)
target_compile_definitions(wetgrain_tests PRIVATE
  WETGRAIN_BINARY="$<TARGET_FILE:wetgrain>" WETGRAIN_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
add_dependencies(wetgrain_tests wetgrain)
include(${Catch2_DIR}/Catch.cmake OPTIONAL RESULT_VARIABLE CATCH_CMAKE)
if(CATCH_CMAKE)
  catch_discover_tests(wetgrain_tests)
else()
  add_test(NAME wetgrain_tests COMMAND wetgrain_tests)
endif()

# The malformed-input corpus (tests/data/bad/manifest.tsv): every case refused with its exit code
# and message, run by a script in four shards so that ctest -j spreads it.
foreach(shard RANGE 3)
  add_test(NAME corpus_bad_inputs_${shard}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/data/bad/run_corpus.sh $<TARGET_FILE:wetgrain> ${shard} 4)
endforeach()

# SIGINT, SIGTERM and SIGKILL sent to a running `wetgrain run` from outside (tests/signals.sh).
add_test(NAME signals_stop_runs COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/signals.sh $<TARGET_FILE:wetgrain>
         ${CMAKE_CURRENT_SOURCE_DIR})

# A benchmark study's points planned, run apart and collected, as the workflow runs them (tests/bench_points.sh).
add_test(NAME bench_points_apart COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/bench_points.sh $<TARGET_FILE:wetgrain>
         ${CMAKE_CURRENT_SOURCE_DIR})
# The scripts behind docs/validation.md's numbers: the force network and the workflow's check (tests/paper_scripts.sh).
add_test(NAME paper_scripts COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/paper_scripts.sh $<TARGET_FILE:wetgrain>
         ${CMAKE_CURRENT_SOURCE_DIR})
# Checkpoint and resume from outside the process, every water mode, both integrators (tests/resume.sh).
foreach(part explicit cvode quasistatic other)
  add_test(NAME resume_${part} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/resume.sh $<TARGET_FILE:wetgrain>
           ${CMAKE_CURRENT_SOURCE_DIR} ${part})
endforeach()

# The figures the models/*.ini headers quote ('# Check: KEY = VALUE +- TOL' lines, checked against
# the scene's stats.json by scripts/check-headers.sh), one test per scene. The scenes take minutes,
# so these tests belong to a configuration of their own and are not in the default suite:
#   ctest -C slow -L slow
file(GLOB WETGRAIN_MODEL_SCENES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/models/*.ini)
foreach(scene ${WETGRAIN_MODEL_SCENES})
  get_filename_component(name ${scene} NAME_WE)
  add_test(NAME header_${name} CONFIGURATIONS slow
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scripts/check-headers.sh $<TARGET_FILE:wetgrain> ${scene})
  set_tests_properties(header_${name} PROPERTIES LABELS slow TIMEOUT 3600)
endforeach()

file(GLOB WETGRAIN_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
foreach(src ${WETGRAIN_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_compile_options(${name} PRIVATE ${WETGRAIN_WARNINGS})
  target_link_libraries(${name} PRIVATE wetgrain_core)
  if(name STREQUAL "bench_newton_matrix")
    target_link_libraries(${name} PRIVATE KLU::KLU)  # it factorises Newton matrices with KLU itself
  endif()
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
endforeach()
