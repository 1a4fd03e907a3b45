# A damaged checkpoint is detected by its checksum manifest and the previous one is used:
# the coupled FSI example runs to t = 0.2 uninterrupted, and to t = 0.1 with checkpoints
# every 0.05 (checkpoint.h5 at 0.1, checkpoint.previous.h5 at 0.05); four bytes of
# checkpoint.h5 are overwritten; the restart to t = 0.2 must say so, continue from t = 0.05
# and give the uninterrupted run's coupling_history.csv to the last digit. With the previous
# checkpoint damaged too, the restart stops with exit code 2 naming both.
#
#   cmake -DVALVESIM=<valvesim> -DCASE=<flexible-plate-duct.yaml> -DWORK=<folder> -P checkpoint_fallback.cmake
cmake_minimum_required(VERSION 3.22)
file(REMOVE_RECURSE "${WORK}")
set(common --set n=8 --set nz=16 --set interval=0)
function(run expect_rc out_var)
  execute_process(COMMAND ${VALVESIM} --log-level info case ${CASE} ${common} ${ARGN}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE log ERROR_VARIABLE log)
  if(NOT rc EQUAL expect_rc)
    message(FATAL_ERROR "valvesim case ${ARGN}: exit ${rc}, expected ${expect_rc}:\n${log}")
  endif()
  set(${out_var} "${log}" PARENT_SCOPE)
endfunction()
function(damage file)  # 64 bytes in the middle overwritten: the size is kept, the content is not
  file(SIZE ${file} size)
  math(EXPR middle "${size} / 2")
  string(REPEAT "damaged!" 8 bytes)
  file(WRITE ${file}.bytes "${bytes}")
  execute_process(COMMAND dd if=${file}.bytes of=${file} bs=1 seek=${middle} count=64 conv=notrunc
                  RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "could not damage ${file}")
  endif()
endfunction()

run(0 log --set end_time=0.2 --output ${WORK}/whole)
run(0 log --set end_time=0.1 --set checkpoint_interval=0.05 --output ${WORK}/parts)
foreach(f checkpoint.h5 checkpoint.checksums checkpoint.previous.h5 checkpoint.previous.checksums)
  if(NOT EXISTS ${WORK}/parts/${f})
    message(FATAL_ERROR "${f} was not written")
  endif()
endforeach()
damage(${WORK}/parts/checkpoint.h5)
run(0 log --set end_time=0.2 --set restart=${WORK}/parts/checkpoint.h5 --output ${WORK}/parts)
if(NOT log MATCHES "checkpoint [^\n]*checkpoint.h5 is damaged \\(checkpoint.h5: checksum [0-9a-f]+, the manifest says [0-9a-f]+\\); continuing from the previous checkpoint")
  message(FATAL_ERROR "the damaged checkpoint was not reported:\n${log}")
endif()
if(NOT log MATCHES "continuing from [^\n]*checkpoint.previous.h5 at t = 0.05 s")
  message(FATAL_ERROR "the restart did not continue from the previous checkpoint:\n${log}")
endif()
file(READ ${WORK}/whole/coupling_history.csv a)
file(READ ${WORK}/parts/coupling_history.csv b)
if(NOT a STREQUAL b)
  message(FATAL_ERROR "coupling_history.csv differs from the uninterrupted run:\n--- whole\n${a}\n--- restarted\n${b}")
endif()

# The fallback kept the intact previous checkpoint: the restart's own checkpoint did not
# rotate the damaged one over it.
run(0 log --set end_time=0.1 --set restart=${WORK}/parts/checkpoint.previous.h5 --output ${WORK}/again)
if(NOT log MATCHES "checkpoint [^\n]*checkpoint.previous.h5 verified")
  message(FATAL_ERROR "checkpoint.previous.h5 no longer verifies after the fallback restart:\n${log}")
endif()

# Both damaged: a clear error, exit 2.
file(REMOVE_RECURSE ${WORK}/parts)
run(0 log --set end_time=0.1 --set checkpoint_interval=0.05 --output ${WORK}/parts)
damage(${WORK}/parts/checkpoint.h5)
damage(${WORK}/parts/checkpoint.previous.h5)
run(2 log --set end_time=0.2 --set restart=${WORK}/parts/checkpoint.h5 --output ${WORK}/parts)
if(NOT log MATCHES "the checkpoint [^\n]*checkpoint.h5 is damaged .* and there is no intact previous checkpoint")
  message(FATAL_ERROR "expected the error naming both damaged checkpoints:\n${log}")
endif()
message(STATUS "checkpoint_fallback: damaged checkpoint detected, previous used, history bitwise equal")
