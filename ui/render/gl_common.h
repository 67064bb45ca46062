// GL declarations for the renderer's own sources: core-profile prototypes from Mesa's headers,
// resolved by libOpenGL (GLVND), so one build works with a GLX (GLFW) or an EGL context.
#pragma once

#ifndef GL_GLEXT_PROTOTYPES
#define GL_GLEXT_PROTOTYPES 1
#endif
#include <GL/gl.h>
#include <GL/glext.h>
