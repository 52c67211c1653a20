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
# One test executable per module folder; files are picked up by glob.
foreach(module scene cluster radiosity render app)
  file(GLOB TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cpp)
  if(TEST_SOURCES)
    add_executable(test_${module} ${TEST_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/test_support.cpp)
    target_include_directories(test_${module} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(test_${module} PRIVATE facerad_render GTest::gtest_main nlohmann_json::nlohmann_json)
    target_compile_definitions(test_${module} PRIVATE
      FACERAD_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      FACERAD_BINARY="$<TARGET_FILE:facerad>")
    add_dependencies(test_${module} facerad)
    gtest_discover_tests(test_${module} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT ${FACERAD_TEST_TIMEOUT})
  endif()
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
