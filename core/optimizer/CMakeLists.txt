# The Riccati interior point's three parts (setup and main loop, evaluations and Newton step,
# line search) are templates on the state and control sizes. Each part is compiled once per
# size, from a generated one-line wrapper, so that no translation unit takes minutes.
set(riccati_sizes "3x2|3, 2" "4x2|4, 2" "5x2|5, 2" "dyn|Eigen::Dynamic, Eigen::Dynamic")
set(riccati_sources)
foreach(part riccati_ipm riccati_ipm_eval riccati_linesearch)
  foreach(size IN LISTS riccati_sizes)
    string(REPLACE "|" ";" size "${size}")
    list(GET size 0 tag)
    list(GET size 1 args)
    set(wrapper ${CMAKE_CURRENT_BINARY_DIR}/${part}_${tag}.cpp)
    file(CONFIGURE OUTPUT ${wrapper} CONTENT
         "#define TLQR_RICCATI_INSTANCE RiccatiIpm<${args}>\n#include \"${CMAKE_CURRENT_SOURCE_DIR}/${part}.cpp\"\n")
    list(APPEND riccati_sources ${wrapper})
  endforeach()
endforeach()
# Its small fixed-size Eigen kernels gain from -O3 (docs/benchmarks.md). In RelWithDebInfo
# they keep line tables only (-g1; perf and backtraces still give file and line): their
# variables live in registers of unrolled code anyway, and full debug information made them
# compile 60 % longer (docs/benchmarks.md "Build").
set_source_files_properties(${riccati_sources} PROPERTIES COMPILE_OPTIONS
                            "-O3;$<$<CONFIG:RelWithDebInfo>:-g1>")

tlqr_add_library(tlqr_optimizer LAYER optimizer
  SOURCES initial_guess.cpp ipopt_nlp.cpp ipopt_optimizer.cpp riccati_optimizer.cpp
          riccati_code.cpp ${riccati_sources}
  PUBLIC tlqr_problem Threads::Threads
  PRIVATE PkgConfig::IPOPT)
