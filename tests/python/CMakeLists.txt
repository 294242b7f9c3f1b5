# The Python module's tests (pytest, Debian's python3-pytest), with the
# build's module on PYTHONPATH.
add_test(NAME python.pytest
  COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(python.pytest PROPERTIES
  LABELS integration
  ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;RASSL_SOURCE_DIR=${PROJECT_SOURCE_DIR};RASSL_BINARY=$<TARGET_FILE:rassl>")
