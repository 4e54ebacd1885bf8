# Fails when a file of lib/tdes/LAYER includes a `tdes/<layer>/` header of a layer not in VISIBLE
# (comma-separated: LAYER itself and the layers below it, as tdes_add_layer declares them); writes
# STAMP when every include is allowed.
# usage: cmake -DLAYER=env -DVISIBLE=env,core -DSOURCE_DIR=... -DSTAMP=... -P CheckLayer.cmake
cmake_minimum_required(VERSION 3.25)
string(REPLACE "," ";" visible "${VISIBLE}")
file(GLOB_RECURSE files ${SOURCE_DIR}/lib/tdes/${LAYER}/*.cc ${SOURCE_DIR}/lib/tdes/${LAYER}/*.h)
set(errors "")
foreach(file ${files})
  file(STRINGS ${file} lines REGEX "^[ \t]*#[ \t]*include[ \t]*[\"<]tdes/")
  foreach(line ${lines})
    string(REGEX MATCH "tdes/([a-z_]+)/[^\">]*" header "${line}")
    set(layer ${CMAKE_MATCH_1})
    if(NOT layer IN_LIST visible)
      file(RELATIVE_PATH rel ${SOURCE_DIR} ${file})
      string(APPEND errors "\n  ${rel}: includes ${header}")
    endif()
  endforeach()
endforeach()
if(errors)
  message(FATAL_ERROR "lib/tdes/${LAYER} may include only tdes/{${VISIBLE}}/ headers "
                      "(docs/architecture.md):${errors}")
endif()
file(WRITE ${STAMP} "")
