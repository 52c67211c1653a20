include(GoogleTest)
# Per-test limit: 10 min in the normal build (the slowest test takes ~25 s on 2 idle cores). Under
# the sanitizers everything runs 5-15x slower (measured: the bench-scaling test 22 s -> >600 s at
# load 10), so that build gets 40 min; a hang still ends the run.
if(FACERAD_SANITIZE)
  set(FACERAD_TEST_TIMEOUT 2400)
else()
  set(FACERAD_TEST_TIMEOUT 600)
endif()
# Files whose file-local helpers repeat an earlier test file's (quote, object_radiosity,
# metadata_value, expect_input_error) stay out of unity batches (see the top-level CMakeLists.txt).
set_source_files_properties(app/test_safe_output.cpp radiosity/test_progressive.cpp render/image_io_test.cpp
                            scene/test_obj_loader.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
# The helpers shared by every test executable, as a static library so that an executable takes
# only the objects it calls: mean_luminance (test_support_image.cpp) reads images through
# OpenImageIO, the rest does not. Not a unity build, which would merge the two objects again.
add_library(facerad_test_support STATIC test_support.cpp test_support_image.cpp)
set_target_properties(facerad_test_support PROPERTIES UNITY_BUILD OFF)
target_include_directories(facerad_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(facerad_test_support PUBLIC facerad_render GTest::gtest)
target_compile_definitions(facerad_test_support PRIVATE
  FACERAD_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  FACERAD_BINARY="$<TARGET_FILE:facerad>")
# Two test executables per module folder (files picked up by glob): test_<module>_images holds
# the files that read or write images (those that include render/image_io.h or call
# mean_luminance), test_<module> the others, linked with --as-needed so that it does not load
# OpenImageIO. Why: OpenImageIO drags in ~260 shared libraries (OpenCV, FFmpeg, DCMTK, OpenVDB,
# ...) that the dynamic loader binds at every start (BIND_NOW), and gtest_discover_tests starts
# one process per test. Measured (median of 5, load ~9): an empty main() linked to OpenImageIO
# starts in 0.63 CPU-s, 0.86 with ASan+UBSan, one linked to OpenEXR alone in 0.00 / 0.09;
# test_scene listing no test 0.01 CPU-s, test_scene_images 0.66 (Release). Files without a TEST
# (shared scene builders) go into both. A file moved by the rule only changes which
# executable runs it; one that reads images without the include still links (OpenImageIO comes
# with facerad_render), it only loads it.
foreach(module scene cluster radiosity render app)
  file(GLOB TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cpp)
  set(plain_sources "")
  set(image_sources "")
  set(helper_sources "")
  foreach(source ${TEST_SOURCES})
    file(READ ${source} text)
    if(NOT text MATCHES "(^|\n)(TEST|TEST_F|TEST_P|TYPED_TEST)\\(")
      list(APPEND helper_sources ${source})
    elseif(text MATCHES "render/image_io\\.h|mean_luminance\\(")
      list(APPEND image_sources ${source})
    else()
      list(APPEND plain_sources ${source})
    endif()
  endforeach()
  foreach(kind plain image)
    if(NOT ${kind}_sources)
      continue()
    endif()
    set(target test_${module})
    if(kind STREQUAL "image")
      set(target test_${module}_images)
    endif()
    add_executable(${target} ${${kind}_sources} ${helper_sources})
    target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(${target} PRIVATE facerad_test_support facerad_render GTest::gtest_main
                          nlohmann_json::nlohmann_json)
    target_link_options(${target} PRIVATE -Wl,--as-needed)
    target_compile_definitions(${target} PRIVATE
      FACERAD_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      FACERAD_BINARY="$<TARGET_FILE:facerad>")
    add_dependencies(${target} facerad)
    gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${FACERAD_TEST_TIMEOUT})
  endforeach()
endforeach()
# The fuzz targets' seed corpora (tests/fuzz/corpus/<target>/), replayed without libFuzzer
# (scripts/fuzz.sh does the fuzzing with clang): every seed through the loaders, in the normal
# and, above all, the sanitizer build.
foreach(target fuzz_obj_loader fuzz_json_scene fuzz_mgf)
  add_executable(replay_${target} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/${target}.cpp
                 ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/replay_corpus.cpp)
  target_link_libraries(replay_${target} PRIVATE facerad_scene)
  add_test(NAME FuzzCorpus.${target} COMMAND replay_${target} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/${target})
  set_tests_properties(FuzzCorpus.${target} PROPERTIES TIMEOUT ${FACERAD_TEST_TIMEOUT})
endforeach()
