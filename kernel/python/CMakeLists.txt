# SPDX-License-Identifier: MIT
# The Python package `xplore`: the nanobind module _core (the kernel's env side) and the
# package's Python files. The build tree holds it as an installed wheel does, in
# <build>/python/xplore/ with lib/ and bin/ beside _core (links to the build's own), so the
# package finds its plugins at lib/xplore/plugins and the command line at bin/xplore in both.
# Built when the Python that CMake finds has nanobind (packaging/python_env.sh makes such a
# virtual environment; `pip install .` brings its own).
if(NOT XPLORE_PYTHON)
  message(STATUS "Python package left out: XPLORE_PYTHON is OFF")
  return()
endif()
find_package(Python 3.9 COMPONENTS Interpreter Development.Module)
if(Python_FOUND)
  execute_process(COMMAND ${Python_EXECUTABLE} -m nanobind --cmake_dir OUTPUT_VARIABLE nanobind_dir
                  OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE nanobind_missing ERROR_QUIET)
endif()
if(NOT Python_FOUND OR nanobind_missing)
  message(STATUS "Python package left out: no Python with nanobind (packaging/python_env.sh makes one)")
  return()
endif()
find_package(nanobind CONFIG REQUIRED PATHS ${nanobind_dir} NO_DEFAULT_PATH)
message(STATUS "Python package: ${Python_EXECUTABLE} (${Python_VERSION}), nanobind ${nanobind_VERSION}")

set(package_dir ${CMAKE_BINARY_DIR}/python/xplore)
nanobind_add_module(xplore_python_core NB_STATIC src/module.cc)
target_link_libraries(xplore_python_core PRIVATE xplore_kernel)
# where the plugins lie below the package, as below an install prefix
target_compile_definitions(xplore_python_core PRIVATE XPLORE_PLUGIN_INSTALL_DIR="${XPLORE_PLUGIN_INSTALL_DIR}")
set_target_properties(xplore_python_core PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${package_dir}
                      INSTALL_RPATH "$ORIGIN/${CMAKE_INSTALL_LIBDIR}")
# the command line and the plugins ship with the package
add_dependencies(xplore_python_core xplore)

file(GLOB python_sources RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/xplore CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/xplore/*.py)
foreach(f ${python_sources})
  configure_file(xplore/${f} ${package_dir}/${f} COPYONLY)
endforeach()
file(MAKE_DIRECTORY ${package_dir})
file(CREATE_LINK ${CMAKE_BINARY_DIR}/lib ${package_dir}/lib SYMBOLIC)
file(CREATE_LINK ${CMAKE_BINARY_DIR}/bin ${package_dir}/bin SYMBOLIC)
# the package's folder and its Python, for the tests (tests/python)
set_property(GLOBAL PROPERTY XPLORE_PYTHON_PATH ${CMAKE_BINARY_DIR}/python)
set_property(GLOBAL PROPERTY XPLORE_PYTHON ${Python_EXECUTABLE})

# A wheel (scikit-build-core, pyproject.toml) installs the whole project with the package as
# its prefix: xplore/_core, xplore/bin/xplore, xplore/lib/.../plugins.
if(SKBUILD)
  install(TARGETS xplore_python_core LIBRARY DESTINATION .)
  foreach(f ${python_sources})
    install(FILES xplore/${f} DESTINATION .)
  endforeach()
endif()
