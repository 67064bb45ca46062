// PNG output of RGB8 images (stb_image_write from libstb).
#pragma once

#include <string>

namespace derg::ui {

// Writes a width × height RGB8 image (rows top first, tightly packed) to `path`.
// false + a message naming the path on failure.
bool write_png(const std::string& path, int width, int height, const unsigned char* rgb, std::string& error);

}  // namespace derg::ui
