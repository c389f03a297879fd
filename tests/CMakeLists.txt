find_package(GTest REQUIRED)
include(GoogleTest)

# One test binary per engine folder: tests/<module>/*.cpp -> test_<module>.
function(cellproj_tests module)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(test_${module} ${sources})
  target_link_libraries(test_${module} PRIVATE ${ARGN} GTest::gtest_main)
  target_include_directories(test_${module} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_${module} PRIVATE
    CELLPROJ_DATA_DIR="${CELLPROJ_DATA_DIR}"
    CELLPROJ_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    CELLPROJ_BINARY="$<TARGET_FILE:cellproj>")
  gtest_discover_tests(test_${module} DISCOVERY_MODE PRE_TEST
    PROPERTIES ENVIRONMENT "UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
endfunction()

cellproj_tests(core cellproj_core)
cellproj_tests(mesh cellproj_mesh)
cellproj_tests(geom cellproj_geom)
cellproj_tests(io cellproj_io)
cellproj_tests(cmd cellproj_io)
cellproj_tests(sort cellproj_sort)
cellproj_tests(reference cellproj_reference)
cellproj_tests(render cellproj_render)
cellproj_tests(optics cellproj_optics)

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
