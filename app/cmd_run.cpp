// derg run: placeholder until its issue lands.
#include "app/commands.h"

#include <cstdio>

namespace derg::app {

int cmd_run(int, char**) {
  std::fprintf(stderr, "derg run: not available in this build yet\n");
  return 2;
}

}  // namespace derg::app
