# SPDX-License-Identifier: MIT
# The Python package against the real Gymnasium (issue 19): one CTest test per pytest file,
# on the build tree's package (<build>/python), with the Python it was built for.
get_property(python GLOBAL PROPERTY XPLORE_PYTHON)
get_property(python_path GLOBAL PROPERTY XPLORE_PYTHON_PATH)
if(NOT python)
  message(STATUS "tests/python left out: the Python package is not built")
  return()
endif()
file(GLOB test_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)
foreach(file ${test_files})
  get_filename_component(name ${file} NAME_WE)
  string(REGEX REPLACE "^test_" "" name ${name})
  add_test(NAME python.${name}
    COMMAND ${python} -m pytest -q -p no:cacheprovider --basetemp=${CMAKE_CURRENT_BINARY_DIR}/${name} ${file})
  set_tests_properties(python.${name} PROPERTIES LABELS python TIMEOUT 600
    ENVIRONMENT "PYTHONPATH=${python_path};PYTHONDONTWRITEBYTECODE=1")
endforeach()
