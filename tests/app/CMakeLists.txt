# The command line (app/): validate, run and --version through the derg executable.
file(GLOB DERG_SHIPPED_SCENARIOS ${PROJECT_SOURCE_DIR}/assets/scenarios/*.yaml)
add_test(NAME cli_validate_shipped COMMAND derg validate ${DERG_SHIPPED_SCENARIOS})
add_test(NAME cli_validate_rejects_bad
         COMMAND derg validate ${PROJECT_SOURCE_DIR}/tests/data/bad/unknown_field.yaml)
set_tests_properties(cli_validate_rejects_bad PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli_run_default
         COMMAND derg run --out ${CMAKE_CURRENT_BINARY_DIR}/cli-default --duration 3 --quiet
                 --fail-on-violation)
add_test(NAME cli_run_inputs_v2
         COMMAND derg run --out ${CMAKE_CURRENT_BINARY_DIR}/cli-inputs --duration 4 --quiet
                 --inputs ${CMAKE_CURRENT_SOURCE_DIR}/inputs_v2.csv --fail-on-violation)
add_test(NAME cli_run_invalid_writes_nothing
         COMMAND ${CMAKE_COMMAND} -DDERG=$<TARGET_FILE:derg>
                 -DSCENARIO=${PROJECT_SOURCE_DIR}/tests/data/bad/unknown_field.yaml
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/cli-invalid
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/run_invalid.cmake)
# `derg --version` prints the project version of CMakeLists.txt's project(VERSION).
string(REPLACE "." "\\." DERG_VERSION_RE "${PROJECT_VERSION}")
add_test(NAME cli_version COMMAND derg --version)
set_tests_properties(cli_version PROPERTIES PASS_REGULAR_EXPRESSION "^derg ${DERG_VERSION_RE}\n$")
# derg falsify: a tiny search, its file replayed by derg run; a bad option is refused. derg soak.
add_test(NAME cli_falsify_default
         COMMAND derg falsify ${PROJECT_SOURCE_DIR}/assets/scenarios/default.yaml --budget-evals 2
                 --duration 2 --quiet --out ${CMAKE_CURRENT_BINARY_DIR}/cli-falsify.csv)
add_test(NAME cli_falsify_replay
         COMMAND derg run ${PROJECT_SOURCE_DIR}/assets/scenarios/default.yaml --quiet --duration 3
                 --out ${CMAKE_CURRENT_BINARY_DIR}/cli-falsify-run
                 --inputs ${CMAKE_CURRENT_BINARY_DIR}/cli-falsify.csv --fail-on-violation)
set_tests_properties(cli_falsify_replay PROPERTIES DEPENDS cli_falsify_default)
add_test(NAME cli_falsify_rejects_bad_dsm
         COMMAND derg falsify ${PROJECT_SOURCE_DIR}/assets/scenarios/default.yaml --dsm nope)
set_tests_properties(cli_falsify_rejects_bad_dsm PROPERTIES PASS_REGULAR_EXPRESSION "unknown DSM 'nope'")
add_test(NAME cli_soak_short COMMAND derg soak --duration 5 --quiet)
# derg bench --compare dmpc: a small run lists every method for the scenario and writes the plot;
# a bad value is refused with a message naming the option.
if(DERG_BUILD_GUI)
  set(DERG_COMPARE_PLOT --plot ${CMAKE_CURRENT_BINARY_DIR}/cli-compare.png)
  set(DERG_COMPARE_PLOT_RE ".*wrote .*cli-compare.png")
else()
  set(DERG_COMPARE_PLOT "")
  set(DERG_COMPARE_PLOT_RE "")
endif()
add_test(NAME cli_bench_compare_dmpc
         COMMAND derg bench --compare dmpc --agents 4 --scenarios crossing --duration 4 ${DERG_COMPARE_PLOT})
set_tests_properties(cli_bench_compare_dmpc PROPERTIES TIMEOUT 120 ENVIRONMENT OMP_WAIT_POLICY=passive
  PASS_REGULAR_EXPRESSION
  "crossing +4 derg-lyap-tubes .*crossing +4 derg-lyap-spheres .*crossing +4 derg-traj-tubes .*crossing +4 dmpc ${DERG_COMPARE_PLOT_RE}")
add_test(NAME cli_bench_compare_rejects_bad COMMAND derg bench --compare dmpc --scenarios nowhere)
set_tests_properties(cli_bench_compare_rejects_bad PROPERTIES
  PASS_REGULAR_EXPRESSION "--scenarios expects swap-sphere, swap-room, crossing or all")
# derg bench --workload swap: a run cut short by --duration reports the arrival at its end, not
# 1.000 at 30 s and 60 s.
add_test(NAME cli_bench_swap_short_run
         COMMAND derg bench --workload swap --agents 8 --layout sphere --dsm lyapunov --protocol tubes
                 --duration 2 --threads 1)
set_tests_properties(cli_bench_swap_short_run PROPERTIES TIMEOUT 60 ENVIRONMENT OMP_WAIT_POLICY=passive
  PASS_REGULAR_EXPRESSION "8 sphere lyapunov +tubes +- +0\\.000 +0\\.000 +0 ")
# ... and a run that arrives after 60 s (κ = 0.025 m/s) reports the fraction at 60 s, not 1.000.
add_test(NAME cli_bench_swap_late_arrival
         COMMAND derg bench --workload swap --agents 8 --layout sphere --dsm lyapunov --protocol tubes
                 --duration 120 --threads 1 --set kappa=0.025)
set_tests_properties(cli_bench_swap_late_arrival PROPERTIES TIMEOUT 60 ENVIRONMENT OMP_WAIT_POLICY=passive
  PASS_REGULAR_EXPRESSION "8 sphere lyapunov +tubes +[6-9][0-9]\\.[0-9]+ s +0\\.000 +0\\.000 +0 |8 sphere lyapunov +tubes +1[01][0-9]\\.[0-9]+ s +0\\.000 +0\\.000 +0 ")
