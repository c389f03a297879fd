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
cellproj_tests(reference cellproj_reference)
if(TARGET test_cmd)
  add_dependencies(test_cmd cellproj)
endif()
