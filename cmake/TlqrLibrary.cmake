# tlqr_add_library(<name> LAYER <layer> SOURCES <src>... [HEADERS <hdr>...]
#                  [PUBLIC <lib>...] [PRIVATE <lib>...] [INTERNAL])
#
# One library of one layer. Its headers sit beside its sources; the build gives the target an
# include root of its own, <build>/include/<name>, holding only this layer's headers as
# tlqr/<layer>/<file> (links to the sources), so a layer sees exactly its own headers and
# those of the libraries it links: including a layer it does not link fails to compile.
# tests/layers/check_layers.py checks the same rule on the text of every #include.
# HEADERS defaults to every *.hpp and *.inc of the source folder. Installed as
# include/tlqr/<layer>/ with the target in the tlqr export set (cmake/TlqrInstall.cmake),
# unless INTERNAL (the libraries that only the tests and benches use: testkit/).
function(tlqr_add_library name)
  cmake_parse_arguments(A "INTERNAL" "LAYER" "SOURCES;HEADERS;PUBLIC;PRIVATE" ${ARGN})
  if(NOT A_HEADERS)
    file(GLOB A_HEADERS CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
         ${CMAKE_CURRENT_SOURCE_DIR}/*.hpp ${CMAKE_CURRENT_SOURCE_DIR}/*.inc)
  endif()
  if(A_SOURCES)
    add_library(${name} STATIC ${A_SOURCES})
    # Position-independent: the Python module (python/) links these static libraries into
    # a shared object.
    set_property(TARGET ${name} PROPERTY POSITION_INDEPENDENT_CODE ON)
    set(scope PUBLIC)
  else()
    add_library(${name} INTERFACE)
    set(scope INTERFACE)
  endif()
  set(root ${PROJECT_BINARY_DIR}/include/${name})
  file(MAKE_DIRECTORY ${root}/tlqr/${A_LAYER})
  foreach(h IN LISTS A_HEADERS)
    file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/${h} ${root}/tlqr/${A_LAYER}/${h} SYMBOLIC)
  endforeach()
  target_include_directories(${name} ${scope} $<BUILD_INTERFACE:${root}>
                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  if(A_PUBLIC)
    target_link_libraries(${name} ${scope} ${A_PUBLIC})
  endif()
  if(A_SOURCES)
    target_link_libraries(${name} PRIVATE $<BUILD_INTERFACE:tlqr_warnings> ${A_PRIVATE})
  endif()
  if(NOT A_INTERNAL)
    set_property(GLOBAL APPEND PROPERTY TLQR_LIBRARIES ${name})
  endif()
  set_property(TARGET ${name} PROPERTY TLQR_LAYER ${A_LAYER})
  list(TRANSFORM A_HEADERS PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
  set_property(TARGET ${name} PROPERTY TLQR_HEADERS ${A_HEADERS})
endfunction()
