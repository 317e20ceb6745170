# CTest driver of fuzz_<NAME>_regressions: runs FUZZER over its seeds (fuzz/corpus/<NAME>) and its
# saved crashes (fuzz/regressions/<NAME>), then fuzzes from them for a few seconds. New inputs go
# to a scratch copy under WORK_DIR, never into the source tree. Fails on any crash, leak,
# sanitizer report, timeout or out-of-memory.
#   cmake -DFUZZER=... -DNAME=... -DSOURCE_DIR=... -DWORK_DIR=... -P run_regressions.cmake
foreach(v FUZZER NAME SOURCE_DIR WORK_DIR)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "run_regressions.cmake: ${v} not set")
  endif()
endforeach()
if(NOT DEFINED SECONDS)
  set(SECONDS 5)
endif()
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR}/new)
set(dirs ${WORK_DIR}/new)
foreach(d ${SOURCE_DIR}/fuzz/corpus/${NAME} ${SOURCE_DIR}/fuzz/regressions/${NAME})
  if(IS_DIRECTORY ${d})
    list(APPEND dirs ${d})
  endif()
endforeach()
execute_process(
  COMMAND ${FUZZER} -max_total_time=${SECONDS} -timeout=10 -rss_limit_mb=2048 -print_final_stats=1
          -artifact_prefix=${WORK_DIR}/ ${dirs}
  RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "fuzz_${NAME}: exit status ${rc}; the failing input is under ${WORK_DIR}/ "
                      "(copy it to fuzz/regressions/${NAME}/ once fixed)")
endif()
