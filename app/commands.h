// The derg command-line programs; each returns the process exit code. main.cpp dispatches.
#pragma once

namespace derg::app {

int cmd_run(int argc, char** argv);            // derg run SCENARIO --out DIR [...]
int cmd_validate(int argc, char** argv);       // derg validate SCENARIO
int cmd_bench(int argc, char** argv);          // derg bench [--agents N] [--json]
int cmd_bench_swap(int argc, char** argv);     // derg bench --workload swap [...] (called by cmd_bench)
int cmd_bench_compare(int argc, char** argv);  // derg bench --compare dmpc [...] (called by cmd_bench)
int cmd_falsify(int argc, char** argv);        // derg falsify SCENARIO [--budget-evals N] [...]
int cmd_soak(int argc, char** argv);           // derg soak [SCENARIO] [--duration S] [...]
int cmd_gui(int argc, char** argv);            // derg gui [SCENARIO]  (also: derg with no argument)
int cmd_agent(int argc, char** argv);          // derg agent SCENARIO --id I  (one DDS swarm process)
int cmd_swarm(int argc, char** argv);          // derg swarm SCENARIO --dds [...]
int cmd_crazyswarm(int argc, char** argv);     // derg crazyswarm --crazyflies FILE [...]
// True when the GUI can open a window here (built with GLFW and a display is present).
bool gui_available();

}  // namespace derg::app
