cmake_minimum_required(VERSION 3.25)
project(cellproj VERSION 0.1 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(CELLPROJ_SANITIZE "Build with -fsanitize=address,undefined" OFF)
option(CELLPROJ_TESTS "Build the tests" ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

add_compile_options(-Wall -Wextra)
# The GLSL/C++ shared math (shaders/include) is float code whose C++ twin
# must round as the shaders do: no fused multiply-add where GLSL says
# `precise` (cell_walk.h edgeSide), whatever -march a build is given.
add_compile_options(-ffp-contract=off)
# Only load the shared libraries a binary uses (OpenImageIO, when it was
# linked, cost 0.4 s of start-up, 261 libraries, to every binary that
# merely linked it).
add_link_options(-Wl,--as-needed)
if(CELLPROJ_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(glm REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(pugixml REQUIRED)
find_package(ZLIB REQUIRED)
find_package(CGAL REQUIRED)
# Image files: OpenEXR and libpng directly (engine/io/image_io.cpp says why
# not OpenImageIO).
find_package(OpenEXR CONFIG REQUIRED)
find_package(PNG REQUIRED)
# Exodus II (libexodusii-dev: no CMake or pkg-config file) and SILO
# (libsilo-dev: pkg-config), for engine/io's readers.
find_path(EXODUS_INCLUDE_DIR exodusII.h REQUIRED)
find_library(EXODUS_LIBRARY exoIIv2c REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SILO REQUIRED IMPORTED_TARGET silo)

# The data sets of ../shared/data (beside the checkout, in CI too).
set(CELLPROJ_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "Real data sets")

# One static library per engine folder. A folder may link only the folders
# above it in DESIGN.md §4; the link graph below is that rule.
function(cellproj_module name)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/engine/${name}/*.cpp)
  add_library(cellproj_${name} STATIC ${sources})
  target_include_directories(cellproj_${name} PUBLIC ${CMAKE_SOURCE_DIR})
  target_link_libraries(cellproj_${name} PUBLIC ${ARGN})
endfunction()

find_package(Threads REQUIRED)
cellproj_module(core glm::glm Threads::Threads)
cellproj_module(mesh cellproj_core)
cellproj_module(geom cellproj_mesh)
target_link_libraries(cellproj_geom PRIVATE CGAL::CGAL)
cellproj_module(io cellproj_geom cellproj_mesh cellproj_core)
target_link_libraries(cellproj_io PRIVATE tomlplusplus::tomlplusplus pugixml::pugixml ZLIB::ZLIB OpenEXR::OpenEXR PNG::PNG
                      ${EXODUS_LIBRARY} PkgConfig::SILO)
target_include_directories(cellproj_io PRIVATE ${EXODUS_INCLUDE_DIR})
cellproj_module(optics cellproj_core)
# The GLSL/C++ shared math (shaders/include/optics_*.h) is included by bare name.
target_include_directories(cellproj_optics PUBLIC ${CMAKE_SOURCE_DIR}/shaders/include)

cellproj_module(view cellproj_geom cellproj_mesh cellproj_core)
cellproj_module(sort cellproj_core)
cellproj_module(reference cellproj_optics cellproj_io cellproj_mesh cellproj_core)
target_link_libraries(cellproj_reference PUBLIC Threads::Threads)
find_package(Vulkan REQUIRED)
include(cmake/Shaders.cmake)
cellproj_module(gpu cellproj_core)
target_link_libraries(cellproj_gpu PUBLIC Vulkan::Vulkan)

cellproj_module(render cellproj_gpu cellproj_reference cellproj_view cellproj_sort cellproj_optics cellproj_geom cellproj_mesh cellproj_core)
find_package(nlohmann_json 3.10 REQUIRED)
target_link_libraries(cellproj_render PUBLIC nlohmann_json::nlohmann_json)
cellproj_add_shaders(TARGET cellproj_render
  SOURCES shaders/project_cells.comp shaders/project_tetra.comp shaders/project_tetra_faces.comp shaders/project_hex.comp shaders/project_hex_count.comp shaders/scan.comp shaders/walk_cells.comp shaders/preintegrate.comp shaders/blend.vert shaders/blend.frag shaders/walk.vert shaders/walk.frag shaders/floor.frag
  INCLUDE_DIRS shaders/include)

find_package(glfw3 3.3 REQUIRED)
# Dear ImGui (libimgui-dev: a static library with its GLFW and Vulkan
# backends, over Debian's stb, libstb-dev), for view's panel.
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
add_executable(cellproj cmd/cellproj.cpp cmd/check.cpp cmd/render.cpp cmd/bench.cpp cmd/view.cpp cmd/view_panel.cpp cmd/export.cpp cmd/regress.cpp cmd/sweep.cpp cmd/scene.cpp)
target_link_libraries(cellproj PRIVATE cellproj_render cellproj_reference cellproj_io glfw PkgConfig::IMGUI)
# sweep runs tools/sweep_chart.py from the source tree.
target_compile_definitions(cellproj PRIVATE CELLPROJ_TOOLS_DIR="${CMAKE_SOURCE_DIR}/tools")

if(CELLPROJ_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
