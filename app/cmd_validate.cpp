// derg validate SCENARIO...: loads each file with the scenario loader and reports the first
// problem of each as file:line:column: field: message. Writes nothing. Exit 0 when all are
// valid, 1 when one is not, 2 on a usage error.
#include "app/commands.h"

#include <cstdio>
#include <string>

#include "core/scenario/loader.h"

namespace derg::app {

int cmd_validate(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: derg validate SCENARIO.yaml [SCENARIO.yaml ...]\n");
    return 2;
  }
  int bad = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::printf(
          "usage: derg validate SCENARIO.yaml [...]\n"
          "Checks scenario files (format: docs/scenario-format.md) without running them.\n"
          "Prints 'FILE: ok' or 'FILE:LINE:COLUMN: FIELD: what is wrong'; exit 1 if any is invalid.\n");
      return 0;
    }
    Error err;
    const scenario::Scenario sc = scenario::load_scenario(arg, err);
    if (!err.ok()) {
      std::fprintf(stderr, "%s\n", err.str().c_str());
      ++bad;
      continue;
    }
    std::printf("%s: ok (%zu agents, %g s, %zu target commands, %zu obstacles)\n", arg.c_str(), sc.sim.agents.size(),
                sc.duration, sc.script.size(), sc.sim.world.cylinders.size());
  }
  return bad ? 1 : 0;
}

}  // namespace derg::app
