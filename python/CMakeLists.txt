# The Python package `tlqr` (docs/python.md): a pybind11 module over the C++ libraries
# (python/src) and the pure-Python half (python/tlqr). Built by the default configure.
#
# The interpreter is Debian's (python3-dev, python3-numpy): /usr/bin/python3 unless
# -DPython_EXECUTABLE=... names another 3.11 or newer.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter of the tlqr package")
endif()
find_package(Python 3.11 COMPONENTS Interpreter Development.Module)
if(NOT Python_FOUND)
  message(FATAL_ERROR "tlqr's Python package needs Python 3.11 or newer with its headers: "
          "install the Debian packages python3-dev python3-numpy (tools/install-deps.sh)")
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.10 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(FATAL_ERROR "tlqr's Python package needs pybind11: install the Debian packages "
          "pybind11-dev python3-pybind11 (tools/install-deps.sh)")
endif()

# The package in the build tree: <build>/python/tlqr/ holds __init__.py, the stubs and the
# module, so PYTHONPATH=<build>/python is all `import tlqr` needs.
set(TLQR_PYTHON_BUILD_DIR ${CMAKE_CURRENT_BINARY_DIR} PARENT_SCOPE)
set(TLQR_PYTHON_EXECUTABLE ${Python_EXECUTABLE} PARENT_SCOPE)
set(pkg ${CMAKE_CURRENT_BINARY_DIR}/tlqr)
set(py_files __init__.py __init__.pyi py.typed)

pybind11_add_module(_tlqr src/module.cpp)
target_link_libraries(_tlqr PRIVATE tlqr_client_lib tlqr_eval tlqr_json tlqr_warnings)
# -Wshadow: pybind11's own headers shadow; keep the rest of the warnings.
target_compile_options(_tlqr PRIVATE -Wno-shadow)
set_target_properties(_tlqr PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${pkg})
foreach(f IN LISTS py_files)
  add_custom_command(TARGET _tlqr POST_BUILD
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/tlqr/${f} ${pkg}/${f})
endforeach()
# The Python files are copied whenever they change, also without a relink.
add_custom_target(tlqr_python ALL
  COMMAND ${CMAKE_COMMAND} -E make_directory ${pkg}
  COMMAND ${CMAKE_COMMAND} -E copy_if_different
          ${CMAKE_CURRENT_SOURCE_DIR}/tlqr/__init__.py ${CMAKE_CURRENT_SOURCE_DIR}/tlqr/__init__.pyi
          ${CMAKE_CURRENT_SOURCE_DIR}/tlqr/py.typed ${pkg}/
  DEPENDS _tlqr
  COMMENT "Python package tlqr in ${CMAKE_CURRENT_BINARY_DIR}")

# Installed into the interpreter's package directory under the prefix: Debian's
# lib/python3/dist-packages for /usr (the package's place), else lib/python3.X/dist-packages
# (which Debian's Python searches under /usr/local). TLQR_PYTHON_INSTALL_DIR overrides it.
set(TLQR_PYTHON_INSTALL_DIR "" CACHE STRING
    "Where the Python package tlqr is installed, relative to the prefix (empty: by the prefix)")
if(TLQR_PYTHON_INSTALL_DIR)
  set(python_dir ${TLQR_PYTHON_INSTALL_DIR})
elseif(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(python_dir lib/python3/dist-packages)
else()
  set(python_dir lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages)
endif()
install(TARGETS _tlqr LIBRARY DESTINATION ${python_dir}/tlqr COMPONENT python)
list(TRANSFORM py_files PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/tlqr/)
install(FILES ${py_files} DESTINATION ${python_dir}/tlqr COMPONENT python)
