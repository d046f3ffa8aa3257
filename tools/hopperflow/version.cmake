# Writes OUT, the program's version source, from `git describe` of SRC at build time (a target
# of every build runs it), touching OUT only when its text changes: a commit relinks, it does not
# recompile the program.
execute_process(COMMAND git describe --always --dirty --tags
                WORKING_DIRECTORY ${SRC}
                OUTPUT_VARIABLE git OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT git)
  set(git "unknown")
endif()
set(text "// Written at build time by tools/hopperflow/version.cmake.\n#include \"version.hpp\"\n\nnamespace hopperflow::cli {\nextern const char* const kVersion = \"${VERSION} (${git})\";\n}\n")
if(EXISTS ${OUT})
  file(READ ${OUT} old)
endif()
if(NOT "${old}" STREQUAL "${text}")
  file(WRITE ${OUT} "${text}")
endif()
