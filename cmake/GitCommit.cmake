# Script (cmake -P), run at every build: writes OUT from the template IN with GW_GIT_COMMIT, the
# work tree's HEAD ("-dirty" with uncommitted changes to tracked files, "unknown" outside git).
# configure_file leaves OUT untouched while the commit stays the same, so nothing recompiles.
execute_process(COMMAND git rev-parse HEAD WORKING_DIRECTORY ${SRC}
  OUTPUT_VARIABLE GW_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE rc)
if(NOT rc EQUAL 0 OR GW_GIT_COMMIT STREQUAL "")
  set(GW_GIT_COMMIT "unknown")
else()
  execute_process(COMMAND git status --porcelain --untracked-files=no WORKING_DIRECTORY ${SRC}
    OUTPUT_VARIABLE dirty OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(NOT dirty STREQUAL "")
    string(APPEND GW_GIT_COMMIT "-dirty")
  endif()
endif()
configure_file(${IN} ${OUT} @ONLY)
