# Packaging tests: a consumer project uses victor through find_package on an
# installed copy and through add_subdirectory (see tests/consumer/).
set(consumer_src "${CMAKE_CURRENT_SOURCE_DIR}/consumer")
set(work "${CMAKE_CURRENT_BINARY_DIR}/packaging")
add_test(NAME "packaging: install"
  COMMAND "${CMAKE_COMMAND}" --install "${PROJECT_BINARY_DIR}" --prefix "${work}/prefix")
add_test(NAME "packaging: find_package consumer"
  COMMAND "${CMAKE_CTEST_COMMAND}" --build-and-test "${consumer_src}" "${work}/find_package"
          --build-generator "${CMAKE_GENERATOR}" --build-options -DCMAKE_PREFIX_PATH=${work}/prefix
          -DVICTOR_CONSUMER_MODE=find_package --test-command consumer)
add_test(NAME "packaging: add_subdirectory consumer"
  COMMAND "${CMAKE_CTEST_COMMAND}" --build-and-test "${consumer_src}" "${work}/add_subdirectory"
          --build-generator "${CMAKE_GENERATOR}"
          --build-options -DVICTOR_CONSUMER_MODE=add_subdirectory -DVICTOR_ROOT=${PROJECT_SOURCE_DIR}
          --test-command consumer)
set_tests_properties("packaging: install" PROPERTIES FIXTURES_SETUP victor_installed)
set_tests_properties("packaging: find_package consumer" PROPERTIES FIXTURES_REQUIRED victor_installed TIMEOUT 600)
set_tests_properties("packaging: add_subdirectory consumer" PROPERTIES TIMEOUT 600)
