# Runs every example of a documentation page, so the page cannot drift from the program:
#
#   cmake -DVALVESIM=<valvesim> -DDOC=<page.md> -DWORK=<folder> -P doc_examples.cmake
#
# In the page, a fenced block preceded by
#   <!-- check: NAME.yaml -->                     is written to WORK/NAME.yaml and run with
#                                                 `valvesim --log-level warn case`, which must exit 0;
#   <!-- check-file: NAME | COMMAND ARGS... -->   is written to WORK/NAME, then COMMAND runs in WORK
#                                                 (e.g. gmsh making a mesh a later example reads).
# Blocks run in page order. WORK is emptied first.
cmake_minimum_required(VERSION 3.22)
foreach(var VALVESIM DOC WORK)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "doc_examples.cmake: -D${var}=... is required")
  endif()
endforeach()
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")
file(READ "${DOC}" text)

set(marker "<!-- check")
set(count 0)
set(failures "")
while(TRUE)
  string(FIND "${text}" "${marker}" at)
  if(at EQUAL -1)
    break()
  endif()
  string(SUBSTRING "${text}" ${at} -1 text)
  string(FIND "${text}" "-->" close)
  string(SUBSTRING "${text}" 0 ${close} tag)
  # The fenced block after the tag: from the line after the opening ``` to the closing ```.
  string(FIND "${text}" "```" open)
  string(SUBSTRING "${text}" ${open} -1 text)
  string(FIND "${text}" "\n" eol)
  math(EXPR begin "${eol} + 1")
  string(SUBSTRING "${text}" ${begin} -1 text)
  string(FIND "${text}" "\n```" end)
  if(end EQUAL -1)
    message(FATAL_ERROR "${DOC}: unterminated code block after '${tag}'")
  endif()
  math(EXPR end_with_newline "${end} + 1")
  string(SUBSTRING "${text}" 0 ${end_with_newline} block)
  math(EXPR after "${end} + 4")
  string(SUBSTRING "${text}" ${after} -1 text)

  if(tag MATCHES "^<!-- check: *([^ ]+) *$")
    set(name "${CMAKE_MATCH_1}")
    file(WRITE "${WORK}/${name}" "${block}")
    execute_process(COMMAND "${VALVESIM}" --log-level warn case "${name}"
                    WORKING_DIRECTORY "${WORK}" RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE out)
    math(EXPR count "${count} + 1")
    if(NOT code STREQUAL "0")
      string(APPEND failures "example ${name}: valvesim case exited with '${code}':\n${out}\n")
    else()
      message(STATUS "ok: ${name}")
    endif()
  elseif(tag MATCHES "^<!-- check-file: *([^ ]+) *\\| *(.+[^ ]) *$")
    set(name "${CMAKE_MATCH_1}")
    separate_arguments(command UNIX_COMMAND "${CMAKE_MATCH_2}")
    file(WRITE "${WORK}/${name}" "${block}")
    execute_process(COMMAND ${command} WORKING_DIRECTORY "${WORK}" RESULT_VARIABLE code
                    OUTPUT_VARIABLE out ERROR_VARIABLE out)
    if(NOT code STREQUAL "0")
      string(APPEND failures "file ${name}: '${CMAKE_MATCH_2}' exited with '${code}':\n${out}\n")
    endif()
  else()
    message(FATAL_ERROR "${DOC}: cannot read the tag '${tag}-->'")
  endif()
endwhile()

if(count EQUAL 0)
  message(FATAL_ERROR "${DOC}: no <!-- check: NAME.yaml --> examples found")
endif()
if(failures)
  message(FATAL_ERROR "${failures}")
endif()
message(STATUS "${count} examples of ${DOC} ran")
