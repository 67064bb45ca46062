// PNG output of RGB8 images (stb_image_write from libstb).
#pragma once

#include "core/common/error.h"

#include <string>

namespace derg::ui {

// Writes a width × height RGB8 image (rows top first, tightly packed) to `path`.
// An error naming the path on failure.
Error write_png(const std::string& path, int width, int height, const unsigned char* rgb);

}  // namespace derg::ui
