cmake_minimum_required(VERSION 3.25)
project(facerad VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(FACERAD_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(FACERAD_BUILD_TESTS "Build the GoogleTest suite" ON)
option(FACERAD_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(FACERAD_NATIVE "Tune for the build machine (-march=native)" OFF)

add_compile_options(-Wall -Wextra -Wno-unused-parameter)
if(FACERAD_NATIVE)
  add_compile_options(-march=native)
endif()
if(FACERAD_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Debian 12 packages (see ../shared/BUILD-NOTES.md: OpenImageIO's CMake config is broken, use pkg-config).
find_package(embree 3 REQUIRED)
find_package(Eigen3 REQUIRED)
find_package(TBB REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(meshoptimizer REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)

# One static library per module; data flows scene -> cluster -> radiosity -> render -> app.
add_subdirectory(src/scene)
add_subdirectory(src/cluster)
add_subdirectory(src/radiosity)
add_subdirectory(src/render)
add_subdirectory(src/app)
# Unity builds (scripts/test.sh turns them on for its sanitizer build, -DCMAKE_UNITY_BUILD=ON): one
# file's anonymous namespace merges with the others' of its unity batch, so files whose file-local
# helpers repeat an earlier file's name (a "redefinition" error there) compile on their own.
set_source_files_properties(${PROJECT_SOURCE_DIR}/src/scene/mgf_transform.cpp DIRECTORY src/scene
                            PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)  # parse_double, as mgf_parser.cpp
set_source_files_properties(${PROJECT_SOURCE_DIR}/src/app/cmd_compare.cpp DIRECTORY src/app
                            PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)  # same_path, as cmd_cluster.cpp
# The one file that calls OpenImageIO stays an object of its own, so that a test executable that
# never reads or writes an image does not link it, nor load OpenImageIO (tests/CMakeLists.txt).
set_source_files_properties(${PROJECT_SOURCE_DIR}/src/render/image_io.cpp DIRECTORY src/render
                            PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)

if(FACERAD_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(FACERAD_BUILD_BENCH)
  find_package(benchmark QUIET)
  add_subdirectory(bench)
endif()
