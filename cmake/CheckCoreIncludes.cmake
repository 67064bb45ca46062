# Fails the build if a file under core/ includes a GL, GLFW, EGL or ImGui header.
# Run as: cmake -DCORE_DIR=<dir> -P CheckCoreIncludes.cmake
file(GLOB_RECURSE files "${CORE_DIR}/*.h" "${CORE_DIR}/*.hpp" "${CORE_DIR}/*.cpp" "${CORE_DIR}/*.cc")
set(bad "")
foreach(f IN LISTS files)
  file(STRINGS "${f}" lines REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"](GL/|GLES|GLFW/|EGL/|KHR/|imgui|backends/|glad)")
  if(lines)
    list(APPEND bad "${f}: ${lines}")
  endif()
endforeach()
if(bad)
  string(REPLACE ";" "\n  " msg "${bad}")
  message(FATAL_ERROR "core/ must not include graphics headers (GL, GLFW, EGL, ImGui):\n  ${msg}")
endif()
