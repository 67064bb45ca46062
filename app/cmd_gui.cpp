// derg gui: placeholder until its issue lands.
#include "app/commands.h"

#include <cstdio>

namespace derg::app {

int cmd_gui(int, char**) {
  std::fprintf(stderr, "derg gui: not available in this build yet\n");
  return 2;
}
bool gui_available() { return false; }
}  // namespace derg::app
