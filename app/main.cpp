// derg: entry point. Dispatches to the sub-commands in app/cmd_*.cpp.
#include "app/commands.h"

#include <cstdio>
#include <cstring>
#include <string>

namespace {

void usage(std::FILE* out) {
  std::fprintf(out,
               "derg — safe real-time control of a Crazyflie swarm with a Distributed Explicit "
               "Reference Governor\n\n"
               "usage:\n"
               "  derg                       GUI on the default scenario (headless run if no display)\n"
               "  derg gui [SCENARIO]        GUI on a scenario\n"
               "  derg run SCENARIO --out DIR [options]   headless replay (see derg run --help)\n"
               "  derg validate SCENARIO     check a scenario file; non-zero exit on error\n"
               "  derg falsify SCENARIO [options]   search operator inputs for the smallest safety\n"
               "                             margin; writes the worst case as an input file\n"
               "                             (see derg falsify --help)\n"
               "  derg soak [SCENARIO] [options]    long flight, looping script and random drags;\n"
               "                             checks NaN, quaternion norm, violations, memory\n"
               "  derg bench [options]       scaling benchmark (see derg bench --help)\n"
               "  derg swarm SCENARIO --dds [options]   one process per drone over DDS, lock-step\n"
               "                             (see derg swarm --help)\n"
               "  derg agent SCENARIO --id I [options]  one drone of a DDS swarm\n"
               "  derg crazyswarm --crazyflies FILE [options]   governors for a Crazyswarm2 server\n"
               "  derg --help | --version\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    if (derg::app::gui_available()) return derg::app::cmd_gui(argc - 1, argv + 1);
    std::fprintf(stderr, "derg: no display found; running the default scenario headless instead\n");
    char prog[] = "run";
    char* args[] = {prog, nullptr};
    return derg::app::cmd_run(1, args);
  }
  const std::string cmd = argv[1];
  if (cmd == "--help" || cmd == "-h" || cmd == "help") {
    usage(stdout);
    return 0;
  }
  if (cmd == "--version") {
    std::printf("derg %s\n", DERG_VERSION);
    return 0;
  }
  if (cmd == "run") return derg::app::cmd_run(argc - 1, argv + 1);
  if (cmd == "validate") return derg::app::cmd_validate(argc - 1, argv + 1);
  if (cmd == "bench") return derg::app::cmd_bench(argc - 1, argv + 1);
  if (cmd == "falsify") return derg::app::cmd_falsify(argc - 1, argv + 1);
  if (cmd == "soak") return derg::app::cmd_soak(argc - 1, argv + 1);
  if (cmd == "gui") return derg::app::cmd_gui(argc - 1, argv + 1);
  if (cmd == "agent") return derg::app::cmd_agent(argc - 1, argv + 1);
  if (cmd == "swarm") return derg::app::cmd_swarm(argc - 1, argv + 1);
  if (cmd == "crazyswarm") return derg::app::cmd_crazyswarm(argc - 1, argv + 1);
  std::fprintf(stderr, "derg: unknown command '%s'\n\n", cmd.c_str());
  usage(stderr);
  return 2;
}
