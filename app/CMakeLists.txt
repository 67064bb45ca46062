# The derg executable: main.cpp dispatches to app/cmd_*.cpp.
file(GLOB DERG_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(derg ${DERG_APP_SOURCES})
target_link_libraries(derg PRIVATE derg::core derg::scenario derg::baselines derg::dds derg::teleop derg_warnings)
# The version `derg --version` prints is the project's (CMakeLists.txt, project(VERSION)).
target_compile_definitions(derg PRIVATE DERG_VERSION="${PROJECT_VERSION}")
# The renderer and the GUI exist only with DERG_BUILD_GUI: `derg run --frames/--video` and
# `derg gui` report their absence otherwise.
if(DERG_BUILD_GUI)
  target_link_libraries(derg PRIVATE derg::render derg::gui)
  target_compile_definitions(derg PRIVATE DERG_HAVE_RENDER=1 DERG_HAVE_GUI=1)
endif()
install(TARGETS derg RUNTIME DESTINATION bin)
