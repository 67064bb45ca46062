# derg::gui — the interactive app: GuiApp (one frame from plain input events, ImGui panels over
# the shared renderer's 3-D room), the viewer of a DDS swarm (ViewerApp, `derg gui --dds`) and the
# GLFW window adapter. GuiApp needs no GLFW, so the
# headless tests drive it through an EGL context.
find_package(glfw3 REQUIRED)
find_package(OpenGL REQUIRED COMPONENTS OpenGL)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)

file(GLOB DERG_GUI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(derg_gui STATIC ${DERG_GUI_SOURCES})
add_library(derg::gui ALIAS derg_gui)
target_compile_definitions(derg_gui PRIVATE GL_GLEXT_PROTOTYPES=1
                           DERG_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")
target_link_libraries(derg_gui PUBLIC derg::core derg::render derg::teleop derg::scenario derg::dds PkgConfig::IMGUI glfw
                      OpenGL::GL yaml-cpp::yaml-cpp PRIVATE derg_warnings)
