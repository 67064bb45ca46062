# teleop: input sources that turn operator intent into target commands (derg::teleop).
file(GLOB DERG_TELEOP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(derg_teleop STATIC ${DERG_TELEOP_SOURCES})
add_library(derg::teleop ALIAS derg_teleop)
target_link_libraries(derg_teleop PUBLIC derg::core yaml-cpp::yaml-cpp PRIVATE derg_warnings)
