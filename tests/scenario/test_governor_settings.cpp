// The governor settings' descriptor table (core/governor/governor_settings.h) and its
// consumers: the docs table, the loader's ranges, input-file round trips, make_model's checks.
#include "core/governor/governor.h"
#include "core/governor/governor_settings.h"
#include "core/scenario/inputs.h"
#include "core/scenario/loader.h"
#include "core/scenario/yaml_read.h"
#include "core/sim/simulation.h"

#include "test_util.h"

#include <gtest/gtest.h>

#include <set>
#include <sstream>

namespace derg::scenario {
namespace {

using governor::kSettings;
using governor::Setting;
using governor::SettingKind;

// The docs row of a setting: | `name` | unit | default | valid | meaning |
std::string doc_row(const Setting& s) {
  const governor::GovernorConfig d{};
  std::string dflt;
  if (s.default_text) dflt = s.default_text;
  else if (s.kind == SettingKind::Switch) dflt = sim::SimConfig{}.use_governor ? "true" : "false";
  else dflt = governor::setting_value_text(s, s.get(d));
  std::string row = "|";
  for (const std::string& cell :
       {"`" + std::string(s.name) + "`", std::string(s.unit), dflt, governor::valid_text(s), std::string(s.meaning)})
    row += cell.empty() ? " |" : " " + cell + " |";
  return row;
}

// The rows of the table under "### `governor`" in docs/scenario-format.md.
std::vector<std::string> doc_table() {
  std::istringstream in(test::read_file(std::string(DERG_SOURCE_DIR) + "/docs/scenario-format.md"));
  std::vector<std::string> rows;
  std::string line;
  bool section = false, table = false;
  while (std::getline(in, line)) {
    if (line.rfind("### ", 0) == 0) {
      if (section) break;
      section = line == "### `governor`";
      continue;
    }
    if (!section) continue;
    if (line.rfind("| `", 0) == 0) {
      table = true;
      rows.push_back(line);
    } else if (table) {
      break;
    }
  }
  return rows;
}

TEST(GovernorSettings, DocsTableMatchesTheDescriptors) {
  std::vector<std::string> want;
  for (const Setting& s : kSettings) want.push_back(doc_row(s));
  const std::vector<std::string> have = doc_table();
  std::string table;
  for (const std::string& r : want) table += r + "\n";
  ASSERT_EQ(have.size(), want.size()) << "docs/scenario-format.md, section governor; the table should read:\n" << table;
  for (std::size_t i = 0; i < want.size(); ++i)
    EXPECT_EQ(have[i], want[i]) << "row " << i << "; the table should read:\n" << table;
}

TEST(GovernorSettings, NamesAreUniqueAndIndexedAsInInputFiles) {
  std::set<std::string> names;
  for (std::size_t i = 0; i < kSettings.size(); ++i) {
    EXPECT_TRUE(names.insert(kSettings[i].name).second) << kSettings[i].name;
    EXPECT_EQ(governor::setting_index(kSettings[i].name), static_cast<int>(i));
    EXPECT_EQ(std::string(kGovernorSettings[i]), kSettings[i].name);
    EXPECT_EQ(kSettings[i].get == nullptr, kSettings[i].kind == SettingKind::Switch) << kSettings[i].name;
  }
  // Indices recorded in input files stay where they were.
  EXPECT_EQ(governor::setting_index("enabled"), 0);
  EXPECT_EQ(governor::setting_index("dsm"), 1);
  EXPECT_EQ(governor::setting_index("kappa"), 3);
  EXPECT_EQ(governor::setting_index("agent_xy_only"), 20);
  EXPECT_EQ(governor::setting_index("neighbour_growth"), 25);
  EXPECT_EQ(governor::setting_index("kapa"), -1);
}

// Each number: the loader accepts its interval's ends (when closed) and refuses a value just
// outside, naming the interval; every setting round-trips through an input file line.
TEST(GovernorSettings, LoaderRangesAndInputLinesFollowTheDescriptors) {
  const std::string head = "version: 1\nagents:\n  - {position: [0, 0, 1]}\n";
  for (std::size_t i = 0; i < kSettings.size(); ++i) {
    const Setting& s = kSettings[i];
    if (s.kind == SettingKind::Number) {
      const governor::SettingInterval& r = s.interval;
      const double out = r.hi + 1.0;
      Error le;
      load_scenario_from_string(head + "governor:\n  " + s.name + ": " + governor::setting_number_text(out) + "\n",
                                "r.yaml", le);
      ASSERT_FALSE(le.ok()) << s.name;
      EXPECT_EQ(le.field, std::string("governor.") + s.name) << le.str();
      const detail::Range loader_range{r.lo, r.hi, r.lo_open, r.hi_open};
      EXPECT_NE(le.str().find("expected a number in " + loader_range.str()), std::string::npos) << le.str();
      const double below = r.lo - 1.0;
      load_scenario_from_string(head + "governor:\n  " + s.name + ": " + governor::setting_number_text(below) + "\n",
                                "r.yaml", le);
      EXPECT_FALSE(le.ok()) << s.name;
    }
    // The default value as an input line, read back to the same value.
    sim::SimConfig cfg;
    const double v = governor_setting_value(cfg, static_cast<int>(i));
    const TargetCommand c = governor_command(1.5, static_cast<int>(i), v);
    const std::string line = format_command(c);
    Error le;
    const auto back = read_inputs_from_string("t_s,agent,x_m,y_m,z_m\n" + line + "\n", "in.csv", 1, le);
    ASSERT_TRUE(le.ok()) << line << ": " << le.str();
    ASSERT_EQ(back.size(), 1u);
    EXPECT_EQ(back[0].setting, static_cast<int>(i));
    EXPECT_EQ(back[0].value, v) << line;
  }
}

// make_model names the setting and its documented range; the cross-field rules hold.
TEST(GovernorSettings, MakeModelReportsTheDescriptorsRange) {
  world::World w;
  const model::VehicleParams prm{};
  const control::LeeGains gains{};
  Error err;
  governor::GovernorConfig g;
  ASSERT_TRUE(governor::make_model(g, w, prm, gains, 0.1, err)) << err.message;
  g.kappa = 11.0;
  EXPECT_FALSE(governor::make_model(g, w, prm, gains, 0.1, err));
  EXPECT_EQ(err.message, "governor.kappa = 11 is outside (0, 10]");
  g = {};
  g.delta_a = g.zeta_a;
  EXPECT_FALSE(governor::make_model(g, w, prm, gains, 0.1, err));
  EXPECT_EQ(err.message, "governor.delta_a = 0.15 is outside (0, zeta_a)");
  g = {};
  g.lyap_decay = 2.0 * std::min(gains.kd_xy, gains.kd_z);
  EXPECT_FALSE(governor::make_model(g, w, prm, gains, 0.1, err));
  EXPECT_EQ(err.message, "governor.lyap_decay = 8 is outside [0, 2·min(kd_xy, kd_z))");
  g = {};
  g.dsm = static_cast<governor::DsmType>(4);
  EXPECT_FALSE(governor::make_model(g, w, prm, gains, 0.1, err));
  EXPECT_EQ(err.message, "governor.dsm = 4 is outside {lyapunov, optimal_lyapunov, trajectory, invariance}");
  g = {};
  g.dsm = governor::DsmType::Invariance;
  g.invariance_vertices = 12.5;
  EXPECT_FALSE(governor::make_model(g, w, prm, gains, 0.1, err));
  EXPECT_EQ(err.message, "governor.invariance_vertices = 12.5 is outside integers in [8, 128]");
}

}  // namespace
}  // namespace derg::scenario
