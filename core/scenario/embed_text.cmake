# Writes the text of IN as a C++ raw string literal into OUT (cmake -DIN=.. -DOUT=.. -P this).
file(READ ${IN} text)
string(FIND "${text}" ")derg_yaml\"" bad)
if(NOT bad EQUAL -1)
  message(FATAL_ERROR "${IN} contains the raw-string delimiter )derg_yaml\"")
endif()
file(WRITE ${OUT} "// Generated from ${IN}; do not edit.\nR\"derg_yaml(${text})derg_yaml\"\n")
