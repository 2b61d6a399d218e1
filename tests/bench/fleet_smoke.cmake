# The fleet benchmark's smoke test (ctest -L bench): a small fleet for a few seconds; the
# run must exit 0 (nothing lost or duplicated) and its last line must be a summary that
# parses, for the mode and fleet size asked, with plans answered.
#   cmake -DFLEET_BENCH=<exe> -DMODE=mpc|report -DROBOTS=20 -DSECONDS=3 -P fleet_smoke.cmake
execute_process(
  COMMAND ${FLEET_BENCH} --robots ${ROBOTS} --seconds ${SECONDS} --warmup-s 1 --mode ${MODE}
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 240)
message("${out}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "fleet_bench exited with ${rc} (1: a reply was lost or duplicated):\n${err}")
endif()
string(STRIP "${out}" out)
string(REGEX REPLACE ".*\n" "" last "${out}")
set(num "[0-9]+(\\.[0-9]+)?")
if(NOT last MATCHES "^fleet: mode=${MODE} robots=${ROBOTS} servers=1 rate_hz=10 plans_per_s=(${num}) p50_ms=${num} p99_ms=${num} max_ms=${num} ticks=([0-9]+) missed=[0-9]+ lost=0 duplicated=0 .* ok=1$")
  message(FATAL_ERROR "the last line is not a summary of ${ROBOTS} robots in mode ${MODE} with nothing lost:\n${last}")
endif()
if(CMAKE_MATCH_1 LESS_EQUAL 0)
  message(FATAL_ERROR "no plans per second in: ${last}")
endif()
message("summary parsed: ${last}")
