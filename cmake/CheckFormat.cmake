# Fails when a C++ source or header of the project differs from what clang-format makes of it
# with the project's .clang-format (run as a ctest: `cmake -DSOURCE_DIR=… -DCLANG_FORMAT=… -P`).
# Fix with: clang-format -i $(git ls-files '*.cpp' '*.h')
file(GLOB_RECURSE files LIST_DIRECTORIES false
     ${SOURCE_DIR}/app/*.cpp ${SOURCE_DIR}/app/*.h ${SOURCE_DIR}/bench/*.cpp ${SOURCE_DIR}/bench/*.h
     ${SOURCE_DIR}/core/*.cpp ${SOURCE_DIR}/core/*.h ${SOURCE_DIR}/teleop/*.cpp ${SOURCE_DIR}/teleop/*.h
     ${SOURCE_DIR}/tests/*.cpp ${SOURCE_DIR}/tests/*.h ${SOURCE_DIR}/ui/*.cpp ${SOURCE_DIR}/ui/*.h)
list(FILTER files EXCLUDE REGEX "/generated/")
set(bad "")
foreach(f IN LISTS files)
  execute_process(COMMAND ${CLANG_FORMAT} --style=file --dry-run --Werror ${f}
                  RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET WORKING_DIRECTORY ${SOURCE_DIR})
  if(NOT rc EQUAL 0)
    file(RELATIVE_PATH rel ${SOURCE_DIR} ${f})
    list(APPEND bad ${rel})
  endif()
endforeach()
list(LENGTH files n)
if(bad)
  list(JOIN bad "\n  " shown)
  message(FATAL_ERROR "not formatted with .clang-format (clang-format -i FILE):\n  ${shown}")
endif()
message(STATUS "${n} files formatted as .clang-format says")
