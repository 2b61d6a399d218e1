# IDL types of the DDS service (tlqr.idl). idlc runs once; the generated C (tlqr.c, tlqr.h)
# is compiled once, into `tlqr_idl`, without our warning flags (it is not our code).
# idlc_generate makes an INTERFACE target whose sources would be compiled again in every
# consumer, so it is linked PRIVATE here and only the include directory is passed on.
idlc_generate(TARGET tlqr_idl_gen FILES ${CMAKE_CURRENT_SOURCE_DIR}/tlqr.idl)

add_library(tlqr_idl STATIC)
target_link_libraries(tlqr_idl PRIVATE $<BUILD_INTERFACE:tlqr_idl_gen> PUBLIC CycloneDDS::ddsc)
# Installed: tlqr.h in include/tlqr/idl/ (cmake/TlqrInstall.cmake), still included as "tlqr.h".
target_include_directories(tlqr_idl PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}>
                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/tlqr/idl>)
set_target_properties(tlqr_idl PROPERTIES LINKER_LANGUAGE C POSITION_INDEPENDENT_CODE ON)
