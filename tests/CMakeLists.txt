include(GoogleTest)
# Per-test limit: 10 min in the normal build (the slowest test takes ~25 s on 2 idle cores). Under
# the sanitizers everything runs 5-15x slower (measured: the bench-scaling test 22 s -> >600 s at
# load 10), so that build gets 40 min; a hang still ends the run.
if(FACERAD_SANITIZE)
  set(FACERAD_TEST_TIMEOUT 2400)
else()
  set(FACERAD_TEST_TIMEOUT 600)
endif()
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
