# Writes OUT (a .cc defining tdes::SourceRevision()) from `git describe --always --dirty` of SRC.
# Run at configure time and again before every build of the library (see CMakeLists.txt), so a
# checkpoint never carries the revision of an older configure; the file is rewritten only when
# the revision changed, so an unchanged tree recompiles nothing.
execute_process(COMMAND git describe --always --dirty --abbrev=12
                WORKING_DIRECTORY ${SRC}
                OUTPUT_VARIABLE revision OUTPUT_STRIP_TRAILING_WHITESPACE
                ERROR_QUIET)
if(NOT revision)
  set(revision "unknown")
endif()
set(content "#include \"tdes/core/source_revision.h\"\nnamespace tdes {\nconst char* SourceRevision() { return \"${revision}\"; }\n}  // namespace tdes\n")
if(EXISTS ${OUT})
  file(READ ${OUT} old)
endif()
if(NOT "${old}" STREQUAL "${content}")
  file(WRITE ${OUT} "${content}")
endif()
