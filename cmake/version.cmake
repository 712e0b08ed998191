# Writes version.h with the current `git describe` at every build (not only at configure time),
# so results never carry a stale commit. configure_file leaves the file alone when nothing
# changed, so an unchanged tree recompiles nothing.
execute_process(COMMAND git describe --always --dirty --tags
                WORKING_DIRECTORY ${SRC}
                OUTPUT_VARIABLE SILO_GIT_DESCRIBE OUTPUT_STRIP_TRAILING_WHITESPACE
                ERROR_QUIET)
if(NOT SILO_GIT_DESCRIBE)
  set(SILO_GIT_DESCRIBE "unknown")
endif()
set(PROJECT_VERSION ${VERSION})
configure_file(${SRC}/src/version.h.in ${OUT} @ONLY)
