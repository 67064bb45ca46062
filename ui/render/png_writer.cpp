// PNG output through stb_image_write (compiled into Debian's libstb; header only declared here).
#include "ui/render/png_writer.h"

#include <stb_image_write.h>

#include <cerrno>
#include <cstring>

namespace derg::ui {

Error write_png(const std::string& path, int width, int height, const unsigned char* rgb) {
  if (width < 1 || height < 1 || !rgb) {
    return Error{"PNG " + path + ": empty image"};
  }
  // Fast settings (the defaults try every row filter at the highest level: ~5x slower for
  // rendered frames that compress about as well).
  stbi_write_png_compression_level = 2;
  stbi_write_force_png_filter = 1;  // "sub": good for smooth shading and flat colour
  errno = 0;
  if (!stbi_write_png(path.c_str(), width, height, 3, rgb, width * 3)) {
    return Error{"cannot write PNG " + path + (errno ? std::string(": ") + std::strerror(errno) : std::string())};
  }
  return {};
}

}  // namespace derg::ui
