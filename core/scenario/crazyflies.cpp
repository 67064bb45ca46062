#include "core/scenario/crazyflies.h"

#include "core/scenario/sections.h"
#include "core/scenario/yaml_read.h"

namespace derg::scenario {

namespace detail {

CrazyfliesFile read_crazyflies(const std::string& path, const model::VehicleParams& base, int max_robots) {
  const std::string text = read_text_file(path, "crazyflies.file", 64u << 20);
  CrazyfliesFile out;
  out.path = path;
  const YAML::Node doc = parse_yaml(text, path);
  const Cur root{&out.path, doc, ""};
  root.expect_map_any();
  if (auto v = root.get("fileversion")) out.fileversion = static_cast<int>(v->as_int(1, 3));

  const Cur robots = root.need("robots");
  robots.expect_map_any();
  if (robots.size() > static_cast<std::size_t>(max_robots))
    robots.fail("has " + std::to_string(robots.size()) + " robots; at most " + std::to_string(max_robots) +
                " are allowed");

  std::optional<Cur> types = root.get("robot_types");
  if (types) types->expect_map_any();
  std::optional<Cur> all = root.get("all");
  if (all) all->expect_map_any();

  // Precedence: robots.<name> > robot_types.<type> > all (later levels override earlier ones).
  for (const auto& [name, rc] : robots.items()) {
    rc.expect_map_any();
    CrazyflieRobot r;
    r.name = name;
    const YAML::Mark m = rc.node.Mark();
    r.line = m.line >= 0 ? m.line + 1 : 0;
    r.column = m.line >= 0 ? m.column + 1 : 0;
    std::optional<Cur> tc;
    if (auto t = rc.get("type")) {
      r.type = t->as_string();
      if (!types) t->fail("robot type '" + r.type + "' given but the file has no robot_types");
      auto found = types->get(r.type.c_str());
      if (!found) t->fail("unknown robot type '" + r.type + "'; it is not under robot_types");
      tc.emplace(*found);
      tc->expect_map_any();
    }
    std::vector<const Cur*> levels;  // lowest precedence first
    if (all) levels.push_back(&*all);
    if (tc) levels.push_back(&*tc);
    levels.push_back(&rc);

    r.params = base;
    for (const Cur* lv : levels) {
      lv->opt("enabled", r.enabled);
      if (auto dv = lv->get("derg_vehicle")) read_vehicle(*dv, r.params);
    }
    if (auto p = rc.get("initial_position")) {
      r.initial_position = p->as_vec3(closed(-1000.0, 1000.0));
    } else if (r.enabled) {
      rc.fail_at(rc.node, rc.sub("initial_position"), "missing required field 'initial_position' of an enabled robot");
    }
    out.robots.push_back(std::move(r));
  }
  return out;
}

}  // namespace detail

CrazyfliesFile load_crazyflies(const std::string& path, const model::VehicleParams& base, Error& err, int max_robots) {
  err.clear();
  try {
    return detail::read_crazyflies(path, base, max_robots);
  } catch (const detail::LoadFailure& f) {
    err = f.err;
  } catch (const std::exception& ex) {
    err.file = path;
    err.message = std::string("unexpected error: ") + ex.what();
  }
  return {};
}

}  // namespace derg::scenario
