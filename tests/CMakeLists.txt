find_package(GTest REQUIRED)
include(GoogleTest)

# One test binary per engine folder: tests/<module>/*.cpp -> test_<module>.
#   cellproj_tests(module libraries... [EXTRA_ENV NAME=VALUE])
# EXTRA_ENV sets one more environment variable for the module's tests (as
# the ENVIRONMENT_MODIFICATION property, since a second ENVIRONMENT entry
# would need a ';' that gtest_discover_tests splits); modules without it get
# exactly UBSAN_OPTIONS as before.
function(cellproj_tests module)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "EXTRA_ENV" "")
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cpp)
  if(NOT sources)
    return()
  endif()
  set(extra_properties "")
  if(arg_EXTRA_ENV)
    if(NOT arg_EXTRA_ENV MATCHES "^([A-Za-z_][A-Za-z0-9_]*)=(.*)$")
      message(FATAL_ERROR "cellproj_tests(${module}): EXTRA_ENV must be NAME=VALUE, not '${arg_EXTRA_ENV}'")
    endif()
    set(extra_properties ENVIRONMENT_MODIFICATION "${CMAKE_MATCH_1}=set:${CMAKE_MATCH_2}")
  endif()
  add_executable(test_${module} ${sources})
  target_link_libraries(test_${module} PRIVATE ${arg_UNPARSED_ARGUMENTS} GTest::gtest_main)
  target_include_directories(test_${module} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_${module} PRIVATE
    CELLPROJ_DATA_DIR="${CELLPROJ_DATA_DIR}"
    CELLPROJ_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    CELLPROJ_BINARY="$<TARGET_FILE:cellproj>")
  gtest_discover_tests(test_${module} DISCOVERY_MODE PRE_TEST
    PROPERTIES ENVIRONMENT "UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1" ${extra_properties})
endfunction()

cellproj_tests(core cellproj_core)
cellproj_tests(mesh cellproj_mesh)
cellproj_tests(geom cellproj_geom)
cellproj_tests(io cellproj_io ${EXODUS_LIBRARY} PkgConfig::SILO EXTRA_ENV "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/support/lsan.supp:print_suppressions=0")
# The Exodus and SILO tests write files of their own with the libraries.
target_include_directories(test_io PRIVATE ${EXODUS_INCLUDE_DIR})
# The binary's GPU commands (view, render) run with validation in these
# tests: the same suppressions as the Vulkan tests.
cellproj_tests(cmd cellproj_io nlohmann_json::nlohmann_json EXTRA_ENV "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/support/lsan.supp:print_suppressions=0")
cellproj_tests(view cellproj_view cellproj_reference cellproj_io)
cellproj_tests(sort cellproj_sort)
cellproj_tests(reference cellproj_reference)
cellproj_tests(render cellproj_render cellproj_io
  EXTRA_ENV "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/support/lsan.supp:print_suppressions=0")
cellproj_tests(optics cellproj_optics)
# Vulkan tests (validation on). Under AddressSanitizer, Mesa, LLVM and the
# validation layer leak at exit; support/lsan.supp suppresses those libraries only.
cellproj_tests(gpu cellproj_gpu EXTRA_ENV "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/support/lsan.supp:print_suppressions=0")
if(TARGET test_gpu)
  cellproj_add_shaders(TARGET test_gpu SOURCES
    ${CMAKE_SOURCE_DIR}/shaders/gpu_selftest/fill.comp
    ${CMAKE_SOURCE_DIR}/shaders/gpu_selftest/indirect.comp
    ${CMAKE_SOURCE_DIR}/shaders/gpu_selftest/triangles.vert
    ${CMAKE_SOURCE_DIR}/shaders/gpu_selftest/triangles.frag)
endif()

# The shared optics headers must stay valid GLSL: compile a small compute
# shader that includes them to SPIR-V.
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)
add_test(NAME optics_glsl_compiles
  COMMAND ${GLSLANG_VALIDATOR} -V -I${CMAKE_SOURCE_DIR}/shaders/include
          ${CMAKE_CURRENT_SOURCE_DIR}/optics/optics_compile.comp -o ${CMAKE_CURRENT_BINARY_DIR}/optics_compile.spv)
if(TARGET test_cmd)
  add_dependencies(test_cmd cellproj)
endif()

# Benchmarks: built with the tests, never run by ctest.
find_package(benchmark REQUIRED)
add_executable(bench_reference bench/reference_bench.cpp)
target_link_libraries(bench_reference PRIVATE cellproj_reference benchmark::benchmark)
target_compile_definitions(bench_reference PRIVATE CELLPROJ_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_executable(bench_view bench/view_bench.cpp)
target_link_libraries(bench_view PRIVATE cellproj_render cellproj_io benchmark::benchmark)

# `cellproj regress` over scenes/ at their [regress] sizes (issue 13), its
# references cached in the build tree; then its report opened in headless
# Chromium, whose images must all decode.
add_test(NAME regress_scenes
  COMMAND cellproj regress ${CMAKE_SOURCE_DIR}/scenes --out ${CMAKE_CURRENT_BINARY_DIR}/regress-report
          --cache ${CMAKE_CURRENT_BINARY_DIR}/regress-cache)
set_tests_properties(regress_scenes PROPERTIES FIXTURES_SETUP regress_report
  ENVIRONMENT "UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1;LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/support/lsan.supp:print_suppressions=0")
add_test(NAME regress_report_loads_in_chromium
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/regress/report_loads.sh ${CMAKE_CURRENT_BINARY_DIR}/regress-report/report.html)
set_tests_properties(regress_report_loads_in_chromium PROPERTIES FIXTURES_REQUIRED regress_report)
