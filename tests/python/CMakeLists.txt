# The Python package's tests (pytest; docs/python.md), one ctest per file, label `python`.
# Each runs Debian's pytest under the interpreter the module was built for, with the package
# of the build tree (PYTHONPATH) and the programs the tests compare against.
set(python_tests solve errors threads simulate service example)
foreach(t IN LISTS python_tests)
  add_test(NAME python_${t}
           COMMAND ${TLQR_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/test_${t}.py)
  set_tests_properties(python_${t} PROPERTIES LABELS python TIMEOUT 600
    ENVIRONMENT "PYTHONPATH=${TLQR_PYTHON_BUILD_DIR};PYTHONDONTWRITEBYTECODE=1;MPLBACKEND=Agg;TLQR_CLIENT_EXE=$<TARGET_FILE:tlqr_client>;TLQR_SERVER_EXE=$<TARGET_FILE:tlqr_server>;TLQR_SOURCE_DIR=${PROJECT_SOURCE_DIR};TLQR_TEST_OUT=${CMAKE_CURRENT_BINARY_DIR}/out")
endforeach()
