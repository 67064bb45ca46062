// Scenario loader (docs/scenario-format.md). Reads strictly: unknown fields, wrong types, values
// out of range, NaN/infinity and duplicate keys are errors with file:line:column and the YAML
// path. Sizes are checked before anything is allocated.
#include "core/scenario/loader.h"

#include "core/governor/governor.h"
#include "core/governor/governor_settings.h"
#include "core/scenario/crazyflies.h"
#include "core/scenario/sections.h"
#include "core/scenario/yaml_read.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <numeric>
#include <tuple>

namespace derg::scenario {

namespace detail {

namespace {

constexpr double kCoordMax = 1e4;  // |coordinate| limit for positions and targets, m

const Range kCoord = closed(-kCoordMax, kCoordMax);
const Range kPositive = open_closed(0.0, 1e300);

}  // namespace

void read_vehicle(const Cur& c, model::VehicleParams& p) {
  c.expect_map({"type", "mass", "arm_length", "inertia", "f_min", "f_max", "thrust_to_torque", "motor_tau",
                "body_radius", "gravity", "tilt"});
  // A type starts from its preset (docs/theory.md §16.3); the other fields override it.
  if (auto t = c.get("type")) {
    model::VehicleType type;
    if (!model::parse_vehicle_type(t->as_string(), type))
      t->fail("unknown vehicle type '" + t->as_string() + "' (crazyflie, f450 or hexrotor)");
    if (type != p.type) p = model::vehicle_preset(type);
  }
  c.opt("mass", p.mass, open_closed(0.0, 20.0));
  c.opt("arm_length", p.arm_length, open_closed(0.0, 1.0));
  c.opt("inertia", p.inertia, open_closed(0.0, 10.0));
  c.opt("f_min", p.f_min, closed(0.0, 100.0));
  c.opt("f_max", p.f_max, open_closed(0.0, 100.0));
  c.opt("thrust_to_torque", p.thrust_to_torque, open_closed(0.0, 0.2));
  c.opt("motor_tau", p.motor_tau, closed(0.0, 0.2));
  c.opt("body_radius", p.body_radius, open_closed(0.0, 2.0));
  c.opt("gravity", p.gravity, open_closed(0.0, 100.0));
  c.opt("tilt", p.tilt, closed(0.0, 0.8));
  if (const Error e = p.validate()) c.fail("invalid vehicle parameters: " + e.message);
}

void read_controller(const Cur& c, control::LeeGains& g) {
  c.expect_map({"kp_xy", "kp_z", "kd_xy", "kd_z", "kR", "kw", "yaw"});
  c.opt("kp_xy", g.kp_xy, open_closed(0.0, 100.0));
  c.opt("kp_z", g.kp_z, open_closed(0.0, 100.0));
  c.opt("kd_xy", g.kd_xy, open_closed(0.0, 50.0));
  c.opt("kd_z", g.kd_z, open_closed(0.0, 50.0));
  c.opt("kR", g.kR, open_closed(0.0, 100.0));
  c.opt("kw", g.kw, open_closed(0.0, 100.0));
  c.opt("yaw", g.yaw, closed(-100.0, 100.0));
  if (const Error e = g.validate()) c.fail("invalid controller gains: " + e.message);
}

void read_governor(const Cur& c, governor::GovernorConfig& g, bool& use_governor) {
  c.expect_map(governor::kSettingNames);
  // Each setting by its descriptor (core/governor/governor_settings.h): numbers inside their
  // interval; the cross-field rules (δ < ζ, decay below 2 min k_d, torque reserve below half the
  // thrust range, horizon/step count) by make_model() and below.
  for (const governor::Setting& s : governor::kSettings) {
    switch (s.kind) {
      case governor::SettingKind::Switch:
        c.opt(s.name, use_governor);
        break;
      case governor::SettingKind::Bool: {
        bool b = s.get(g) != 0.0;
        c.opt(s.name, b);
        s.set(g, b ? 1.0 : 0.0);
        break;
      }
      case governor::SettingKind::Enum:
        if (auto d = c.get(s.name)) s.set(g, d->as_enum({s.names, static_cast<std::size_t>(s.n_names)}));
        break;
      case governor::SettingKind::Number: {
        const governor::SettingInterval& r = s.interval;
        double x = s.get(g);
        c.opt(s.name, x, Range{r.lo, r.hi, r.lo_open, r.hi_open});
        s.set(g, x);
        break;
      }
    }
  }
  for (const governor::Setting& s : governor::kSettings) {
    if (s.bound != governor::SettingBound::BelowSetting) continue;
    const governor::Setting& z = governor::kSettings[static_cast<std::size_t>(governor::setting_index(s.below))];
    const double delta = s.get(g), zeta = z.get(g);
    if (!(delta < zeta)) {
      auto at = c.get(s.name) ? c.get(s.name) : c.get(z.name);
      (at ? *at : c)
          .fail(std::string(s.name) + " = " + fmt(delta) + " " + s.unit + " must be below " + z.name + " = " +
                fmt(zeta) + " " + z.unit + " (static margin inside the influence margin, §2.2)");
    }
  }
  if (g.pred_horizon / g.pred_dt > 2000.0 + 1e-9) {
    auto at = c.get("pred_horizon") ? c.get("pred_horizon") : c.get("pred_dt");
    (at ? *at : c)
        .fail("pred_horizon / pred_dt = " + fmt(g.pred_horizon / g.pred_dt) +
              " prediction steps; at most 2000 are allowed");
  }
}

namespace {

// Where an agent came from, for placement errors.
struct Origin {
  std::string file;
  int line = 0, column = 0;
  std::string field;
};

Origin origin_of(const Cur& c) {
  Origin o;
  o.file = *c.file;
  const YAML::Mark m = c.node.Mark();
  if (m.line >= 0) {
    o.line = m.line + 1;
    o.column = m.column + 1;
  }
  o.field = c.path;
  return o;
}

[[noreturn]] void fail_origin(const Origin& o, const std::string& msg) {
  Error e;
  e.file = o.file;
  e.line = o.line;
  e.column = o.column;
  e.field = o.field;
  e.message = msg;
  throw LoadFailure{e};
}

// Follows a dotted path ("rates.physics") from the root; returns the deepest node found.
YAML::Node find_node(const YAML::Node& root, const std::string& path) {
  YAML::Node cur = root;
  std::size_t pos = 0;
  while (pos < path.size()) {
    std::size_t dot = path.find('.', pos);
    if (dot == std::string::npos) dot = path.size();
    const std::string key = path.substr(pos, dot - pos);
    if (!cur.IsMap()) break;
    const YAML::Node& cc = cur;
    YAML::Node next;
    bool found = false;
    for (auto it = cc.begin(); it != cc.end(); ++it)
      if (it->first.IsScalar() && it->first.Scalar() == key) {
        next.reset(it->second);
        found = true;
        break;
      }
    if (!found) break;
    cur.reset(next);
    pos = dot + 1;
  }
  return cur;
}

struct Loader {
  std::string file;      // for messages
  std::string base_dir;  // relative paths resolve here
  YAML::Node doc;
  Scenario sc;
  std::vector<Origin> origins;  // one per agent
  std::map<std::string, int> by_name;

  void load(const std::string& text) {
    doc = parse_yaml(text, file);
    const Cur root{&file, doc, ""};
    if (!doc.IsDefined() || doc.IsNull())
      root.fail("the scenario is empty; expected a mapping starting with 'version: 1'");
    root.expect_map({"version",    "name",         "description", "duration",   "seed",         "room",
                     "obstacles",  "agent_radius", "rates",       "noise",      "channel",      "vehicle",
                     "controller", "governor",     "agents",      "crazyflies", "takeoff",      "targets",
                     "formations", "outputs",      "stall",       "movers",     "mover_horizon"});
    const Cur ver = root.need("version");
    const std::int64_t v = ver.as_int(0, 1000000);
    if (v != 1) ver.fail("unsupported version " + std::to_string(v) + "; this derg reads version 1");
    sc.version = 1;
    sc.source = file;
    sc.name = std::filesystem::path(file).stem().string();
    root.opt("name", sc.name);
    root.opt("description", sc.description);
    root.opt("duration", sc.duration, open_closed(0.0, kMaxDuration));
    if (auto s = root.get("seed")) sc.sim.seed = s->as_u64();

    sim::SimConfig& cfg = sc.sim;
    if (auto c = root.get("room")) read_room(*c);
    if (auto c = root.get("obstacles")) read_obstacles(*c);
    if (auto c = root.get("movers")) read_movers(*c);
    root.opt("mover_horizon", sc.sim.mover_horizon, closed(0.0, 10.0));
    root.opt("agent_radius", cfg.agent_radius, open_closed(0.0, 1.0));
    if (auto c = root.get("rates")) {
      c->expect_map({"physics", "control"});
      c->opt("physics", cfg.physics_rate, closed(1000.0, 100000.0));
      c->opt("control", cfg.control_rate, closed(10.0, 10000.0));
      const double ratio = cfg.physics_rate / cfg.control_rate;
      if (std::abs(ratio - std::round(ratio)) > 1e-9 || ratio < 1.0)
        c->fail("rates.physics (" + fmt(cfg.physics_rate) + " Hz) must be a whole multiple of rates.control (" +
                fmt(cfg.control_rate) + " Hz)");
    }
    if (auto c = root.get("noise")) {
      c->expect_map({"mode", "position_std", "velocity_std", "position_bound", "velocity_bound", "bias_period"});
      if (auto m = c->get("mode"))
        cfg.noise.mode =
            static_cast<sim::NoiseMode>(m->as_enum({sim::kNoiseModeNames.data(), sim::kNoiseModeNames.size()}));
      c->opt("position_std", cfg.noise.position_std, closed(0.0, 0.1));
      c->opt("velocity_std", cfg.noise.velocity_std, closed(0.0, 1.0));
      c->opt("position_bound", cfg.noise.position_bound, closed(0.0, 0.1));
      c->opt("velocity_bound", cfg.noise.velocity_bound, closed(0.0, 1.0));
      c->opt("bias_period", cfg.noise.bias_period, open_closed(0.0, 3600.0));
    }
    if (auto c = root.get("channel")) {
      c->expect_map({"range", "delay", "loss", "timeout"});
      c->opt("range", cfg.channel.range, open_closed(0.0, 1e9));
      c->opt("delay", cfg.channel.delay, closed(0.0, 1.0));
      c->opt("loss", cfg.channel.loss, closed(0.0, 0.999));
      c->opt("timeout", cfg.channel.timeout, open_closed(0.0, 10.0));
    }
    if (auto c = root.get("stall")) {
      c->expect_map({"time", "progress", "away"});
      c->opt("time", cfg.stall.time, open_closed(0.0, 3600.0));
      c->opt("progress", cfg.stall.progress, open_closed(0.0, 1.0));
      c->opt("away", cfg.stall.away, open_closed(0.0, 10.0));
    }
    model::VehicleParams base;
    if (auto c = root.get("vehicle")) read_vehicle(*c, base);
    // A vehicle type brings its controller gains (docs/theory.md §16.4); `controller` overrides them.
    cfg.gains = control::default_gains(base.type);
    if (auto c = root.get("controller")) read_controller(*c, cfg.gains);
    if (auto c = root.get("governor")) read_governor(*c, cfg.governor, cfg.use_governor);
    // The governor's staleness timeout follows channel.timeout unless the governor sets its own.
    {
      auto g = root.get("governor");
      if (!(g && g->node.IsMap() && g->get("neighbour_timeout"))) cfg.governor.neighbour_timeout = cfg.channel.timeout;
    }
    if (auto c = root.get("outputs")) {
      c->expect_map({"log_rate", "settle_tolerance", "log_csv"});
      c->opt("log_rate", sc.outputs.log_rate, open_closed(0.0, 10000.0));
      c->opt("settle_tolerance", sc.outputs.settle_tolerance, open_closed(0.0, 10.0));
      c->opt("log_csv", sc.outputs.log_csv);
      if (sc.outputs.log_rate > cfg.control_rate)
        c->need("log_rate")
            .fail("log_rate " + fmt(sc.outputs.log_rate) + " Hz is above rates.control = " + fmt(cfg.control_rate) +
                  " Hz");
    }

    // Agents: the crazyflies.yaml robots first (file order, enabled only), then `agents:`.
    std::optional<Cur> cf = root.get("crazyflies");
    std::optional<Cur> ag = root.get("agents");
    if (!cf && !ag) root.fail("no agents: give an 'agents:' list or a 'crazyflies:' file");
    if (cf) read_crazyflies_section(*cf, base);
    if (ag) read_agents(*ag, base);
    if (cfg.agents.empty()) (ag ? *ag : *cf).fail("no agents: every robot is disabled and the agents list is empty");
    check_placement();

    if (auto c = root.get("takeoff")) {
      c->expect_map({"height", "time", "enabled"});
      c->opt("height", sc.takeoff.height, open_closed(0.0, kCoordMax));
      c->opt("time", sc.takeoff.time, closed(0.0, sc.duration));
      c->opt("enabled", takeoff_enabled);
      const double top = cfg.world.room.max.z() - cfg.world.room.min.z();
      if (sc.takeoff.height >= top)
        c->need("height").fail("take-off height " + fmt(sc.takeoff.height) +
                               " m is not below the ceiling (room height " + fmt(top) + " m)");
    }
    if (auto c = root.get("targets")) read_targets(*c);
    if (auto c = root.get("formations")) read_formations(*c);
    add_takeoff();
    std::stable_sort(sc.script.begin(), sc.script.end(),
                     [](const TargetCommand& a, const TargetCommand& b) { return a.t < b.t; });

    // Backstops: the simulation's and the governor's own validation, on the same error type.
    if (const Error e = cfg.validate()) fail_sim(e.message);
    Error gerr;
    governor::ModelPtr m = governor::make_model(cfg.governor, cfg.world, cfg.agents.front().params, cfg.gains,
                                                cfg.agent_radius, gerr, 1.0 / cfg.control_rate);
    if (!m) {
      if (gerr.ok()) gerr.message = "the governor rejected the configuration";
      const Cur g{&file, find_node(doc, "governor"), "governor"};
      g.fail("invalid governor configuration: " + gerr.message);
    }
    if (const Error e = cfg.validate_first_contact(*m)) fail_sim(e.message);
    if (const Error e = cfg.validate_start()) fail_sim(e.message);
  }

  void read_room(const Cur& c) {
    c.expect_map({"min", "max"});
    world::Room& room = sc.sim.world.room;
    c.opt("min", room.min, kCoord);
    c.opt("max", room.max, kCoord);
    for (int i = 0; i < 3; ++i)
      if (!(room.max[i] - room.min[i] >= 0.2))
        c.fail(std::string("room.max.") + "xyz"[i] + " must exceed room.min." + "xyz"[i] + " by at least 0.2 m");
  }

  void read_obstacles(const Cur& c) {
    c.expect_seq(kMaxObstacles);
    sc.sim.world.cylinders.reserve(c.size());
    for (std::size_t i = 0; i < c.size(); ++i) {
      const Cur o = c.at(i);
      o.expect_map({"type", "x", "y", "radius"});
      if (auto t = o.get("type")) t->as_enum({"cylinder"});
      world::Cylinder cyl;
      cyl.x = o.need("x").as_double(kCoord);
      cyl.y = o.need("y").as_double(kCoord);
      cyl.radius = o.need("radius").as_double(open_closed(0.0, kCoordMax));
      sc.sim.world.cylinders.push_back(cyl);
    }
  }

  // People walking through the room (docs/scenario-format.md "movers", docs/theory.md §15).
  void read_movers(const Cur& c) {
    c.expect_seq(kMaxMovers);
    const world::Room& room = sc.sim.world.room;
    const double top = room.max.z() - room.min.z();
    for (std::size_t i = 0; i < c.size(); ++i) {
      const Cur o = c.at(i);
      o.expect_map({"name", "kind", "radius", "height", "max_speed", "path"});
      if (auto k = o.get("kind")) k->as_enum({"person"});
      sim::MoverSetup m;
      m.name = "person" + std::to_string(i + 1);
      o.opt("name", m.name);
      o.opt("radius", m.radius, open_closed(0.0, 2.0));
      o.opt("height", m.height, open_closed(0.0, top));
      if (!(m.height > m.radius))
        o.need("height").fail("height " + fmt(m.height) + " m must exceed the radius " + fmt(m.radius) + " m");
      m.max_speed = o.need("max_speed").as_double(open_closed(0.0, 10.0));
      const Cur p = o.need("path");
      p.expect_seq(kMaxScriptCommands);
      if (p.size() == 0) p.fail("the path is empty; expected at least one waypoint {t, at: [x, y]}");
      for (std::size_t k = 0; k < p.size(); ++k) {
        const Cur w = p.at(k);
        w.expect_map({"t", "at"});
        sim::MoverWaypoint wp;
        const Cur tc = w.need("t");
        wp.t = tc.as_double(closed(0.0, kMaxDuration));
        if (k > 0 && !(wp.t > m.path.back().t))
          tc.fail("waypoint times must increase (previous t = " + fmt(m.path.back().t) + " s)");
        const Cur at = w.need("at");
        at.expect_seq(2);
        if (at.size() != 2) at.fail("expected [x, y], two numbers in m");
        wp.x = at.at(0).as_double(closed(room.min.x(), room.max.x()));
        wp.y = at.at(1).as_double(closed(room.min.y(), room.max.y()));
        m.path.push_back(wp);
      }
      sc.sim.movers.push_back(std::move(m));
    }
  }

  void add_agent(sim::AgentSetup a, Origin o, const Cur& where) {
    if (a.name.empty()) a.name = "cf" + std::to_string(sc.sim.agents.size() + 1);
    if (!by_name.emplace(a.name, static_cast<int>(sc.sim.agents.size())).second)
      where.fail("agent name '" + a.name + "' is used twice; names must be unique");
    sc.sim.agents.push_back(std::move(a));
    origins.push_back(std::move(o));
  }

  void read_crazyflies_section(const Cur& c, const model::VehicleParams& base) {
    std::string path;
    bool landed = true;
    if (c.node.IsScalar()) {
      path = c.as_string();
    } else {
      c.expect_map({"file", "landed"});
      path = c.need("file").as_string();
      c.opt("landed", landed);
    }
    const Cur pc = c.node.IsScalar() ? Cur{c.file, c.node, c.path} : c.need("file");
    if (path.empty()) pc.fail("expected the path of a crazyflies.yaml file");
    std::filesystem::path p(path);
    if (p.is_relative()) p = std::filesystem::path(base_dir) / p;
    try {
      CrazyfliesFile f = read_crazyflies(p.lexically_normal().string(), base, kMaxAgents);
      for (CrazyflieRobot& r : f.robots) {
        if (!r.enabled) continue;
        sim::AgentSetup a;
        a.name = r.name;
        a.p0 = r.initial_position;
        a.landed = landed;
        a.params = r.params;
        add_agent(std::move(a), Origin{f.path, r.line, r.column, "robots." + r.name}, pc);
      }
    } catch (LoadFailure& f) {
      // A missing file is reported at the scenario's field that names it.
      if (f.err.line == 0 && f.err.field == "crazyflies.file") {
        Error e = f.err;
        const YAML::Mark m = pc.node.Mark();
        e.message = "cannot open crazyflies file '" + p.string() + "' (missing or unreadable)";
        e.file = file;
        e.line = m.line + 1;
        e.column = m.column + 1;
        e.field = pc.path;
        throw LoadFailure{e};
      }
      throw;
    }
  }

  void read_agents(const Cur& c, const model::VehicleParams& base) {
    c.expect_seq(kMaxAgents);
    if (sc.sim.agents.size() + c.size() > static_cast<std::size_t>(kMaxAgents))
      c.fail("too many agents in total; at most " + std::to_string(kMaxAgents) + " are allowed");
    sc.sim.agents.reserve(sc.sim.agents.size() + c.size());
    for (std::size_t i = 0; i < c.size(); ++i) {
      const Cur a = c.at(i);
      a.expect_map({"name", "position", "yaw", "landed", "vehicle", "hand_flown"});
      sim::AgentSetup s;
      s.params = base;
      a.opt("name", s.name);
      s.p0 = a.need("position").as_vec3(kCoord);
      a.opt("yaw", s.yaw0, closed(-100.0, 100.0));
      a.opt("landed", s.landed);
      if (auto v = a.get("vehicle")) {
        read_vehicle(*v, s.params);
        // One governor model serves every agent (docs/theory.md §16): one vehicle type per scenario.
        if (s.params.type != base.type)
          v->fail(std::string("vehicle.type ") + model::kVehicleTypeNames[static_cast<int>(s.params.type)] +
                  " differs from the scenario's " + model::kVehicleTypeNames[static_cast<int>(base.type)] +
                  ": every agent flies the scenario's vehicle type (set it in the top-level vehicle)");
      }
      if (auto h = a.get("hand_flown")) {
        // Flown by hand outside the governor (docs/theory.md §15).
        // `active: false` gives the bounds of a drone that starts governed and is taken by hand
        // later (a `hand` input line or the GUI).
        h->expect_map({"max_speed", "max_accel", "enforce", "active"});
        s.hand_flown.on = true;
        s.hand_flown.max_speed = h->need("max_speed").as_double(open_closed(0.0, 10.0));
        h->opt("max_accel", s.hand_flown.max_accel, open_closed(0.0, 50.0));
        h->opt("enforce", s.hand_flown.enforce);
        h->opt("active", s.hand_flown.on);
      }
      add_agent(std::move(s), origin_of(a.need("position")), a);
    }
  }

  // Initial placement: inside the room and clear of obstacles, no two bodies overlapping.
  void check_placement() {
    const sim::SimConfig& cfg = sc.sim;
    const double R = cfg.agent_radius;
    const double floor_z = cfg.world.room.min.z();
    std::vector<Vec3> p(cfg.agents.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
      const sim::AgentSetup& a = cfg.agents[i];
      p[i] = a.p0;
      // A landed agent rests on the floor: only walls and obstacles count.
      Vec3 q = a.p0;
      if (a.landed) {
        p[i].z() = floor_z;
        q.z() = floor_z + R;
      }
      const double cl = cfg.world.clearance(q, R);
      if (cl < 0.0)
        fail_origin(origins[i], "agent '" + a.name +
                                    "' starts inside a wall or an obstacle: its body "
                                    "(radius agent_radius = " +
                                    fmt(R) + " m) lacks " + fmt(-cl) +
                                    " m of clearance; expected a start position inside the room");
    }
    // Sweep along x: only agents within 2R in x can overlap.
    std::vector<int> order(p.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(),
              [&](int a, int b) { return p[a].x() < p[b].x() || (p[a].x() == p[b].x() && a < b); });
    for (std::size_t k = 0; k < order.size(); ++k)
      for (std::size_t l = k + 1; l < order.size() && p[order[l]].x() - p[order[k]].x() < 2 * R; ++l) {
        const int i = std::min(order[k], order[l]), j = std::max(order[k], order[l]);
        const double d = (p[i] - p[j]).norm();
        if (d < 2 * R)
          fail_origin(origins[j], "agent '" + cfg.agents[j].name + "' overlaps agent '" + cfg.agents[i].name +
                                      "' at the start: centres " + fmt(d) +
                                      " m apart; expected at least 2 agent_radius = " + fmt(2 * R) + " m");
      }
  }

  // An agent named by name or 0-based index.
  int agent_ref(const Cur& c) const {
    if (c.node.IsScalar() && !c.node.Scalar().empty() &&
        std::all_of(c.node.Scalar().begin(), c.node.Scalar().end(),
                    [](unsigned char ch) { return std::isdigit(ch); }) &&
        c.node.Tag() != "!") {
      const auto n = static_cast<std::int64_t>(sc.sim.agents.size());
      return static_cast<int>(c.as_int(0, n - 1));
    }
    const std::string s = c.as_string();
    auto it = by_name.find(s);
    if (it == by_name.end()) c.fail("unknown agent '" + s + "'; expected an agent name or index");
    return it->second;
  }

  void push_command(const Cur& where, double t, int agent, const Vec3& r) {
    if (sc.script.size() >= kMaxScriptCommands)
      where.fail("too many target commands; at most " + std::to_string(kMaxScriptCommands));
    sc.script.push_back(TargetCommand{t, agent, r});
  }

  void read_targets(const Cur& c) {
    c.expect_seq(kMaxScriptCommands);
    for (std::size_t i = 0; i < c.size(); ++i) {
      const Cur e = c.at(i);
      e.expect_map({"agent", "waypoints"});
      const int agent = agent_ref(e.need("agent"));
      const Cur w = e.need("waypoints");
      w.expect_seq(kMaxScriptCommands);
      double last = -1.0;
      for (std::size_t k = 0; k < w.size(); ++k) {
        const Cur wp = w.at(k);
        wp.expect_map({"t", "p"});
        const Cur tc = wp.need("t");
        const double t = tc.as_double(closed(0.0, sc.duration));
        if (t < last) tc.fail("waypoint times must not decrease (previous t = " + fmt(last) + " s)");
        last = t;
        push_command(wp, t, agent, wp.need("p").as_vec3(kCoord));
      }
    }
  }

  void read_formations(const Cur& c) {
    c.expect_seq(kMaxScriptCommands);
    const std::size_t n = sc.sim.agents.size();
    double last = -1.0;
    for (std::size_t i = 0; i < c.size(); ++i) {
      const Cur f = c.at(i);
      f.expect_map({"t", "points", "offset", "scale"});
      const Cur tc = f.need("t");
      const double t = tc.as_double(closed(0.0, sc.duration));
      if (t < last) tc.fail("formation times must not decrease (previous t = " + fmt(last) + " s)");
      last = t;
      Vec3 offset = Vec3::Zero();
      double scale = 1.0;
      f.opt("offset", offset, kCoord);
      f.opt("scale", scale, open_closed(0.0, 1000.0));
      const Cur pts = f.need("points");
      pts.expect_seq(kMaxAgents);
      if (pts.size() != n)
        pts.fail("has " + std::to_string(pts.size()) + " points; expected one per agent (" + std::to_string(n) + ")");
      for (std::size_t k = 0; k < n; ++k) {
        const Cur pk = pts.at(k);
        const Vec3 r = offset + scale * pk.as_vec3(kCoord);
        if (!(r.cwiseAbs().maxCoeff() <= kCoordMax))
          pk.fail("point after offset and scale is beyond ±" + fmt(kCoordMax) + " m");
        push_command(pk, t, static_cast<int>(k), r);
      }
    }
  }

  // Landed agents get a take-off target unless the script commands them by takeoff.time.
  void add_takeoff() {
    if (!takeoff_enabled) return;
    std::vector<char> commanded(sc.sim.agents.size(), 0);
    for (const TargetCommand& c : sc.script)
      if (c.t <= sc.takeoff.time) commanded[static_cast<std::size_t>(c.agent)] = 1;
    const double floor_z = sc.sim.world.room.min.z();
    for (std::size_t i = 0; i < sc.sim.agents.size(); ++i) {
      const sim::AgentSetup& a = sc.sim.agents[i];
      if (!a.landed || commanded[i]) continue;
      sc.script.push_back(
          TargetCommand{sc.takeoff.time, static_cast<int>(i), Vec3(a.p0.x(), a.p0.y(), floor_z + sc.takeoff.height)});
    }
  }

  // Maps a SimConfig::validate() message to the YAML field it names.
  [[noreturn]] void fail_sim(const std::string& msg) const {
    static const std::pair<const char*, const char*> kMap[] = {{"physics_rate", "rates.physics"},
                                                               {"control_rate", "rates.control"},
                                                               {"agent_radius", "agent_radius"},
                                                               {"noise.position_std", "noise.position_std"},
                                                               {"noise.velocity_std", "noise.velocity_std"},
                                                               {"noise.position_bound", "noise.position_bound"},
                                                               {"noise.velocity_bound", "noise.velocity_bound"},
                                                               {"noise.bias_period", "noise.bias_period"},
                                                               {"channel.range", "channel.range"},
                                                               {"channel.delay", "channel.delay"},
                                                               {"channel.loss", "channel.loss"},
                                                               {"channel.timeout", "channel.timeout"},
                                                               {"stall.time", "stall.time"},
                                                               {"stall.progress", "stall.progress"},
                                                               {"stall.away", "stall.away"},
                                                               {"controller", "controller"},
                                                               {"room", "room"},
                                                               {"agent", "agents"},
                                                               {"obstacle", "obstacles"}};
    std::string path;
    for (const auto& [key, yaml] : kMap)
      if (msg.find(key) != std::string::npos) {
        path = yaml;
        break;
      }
    const Cur c{&file, find_node(doc, path), path};
    c.fail("invalid simulation configuration: " + msg);
  }

  bool takeoff_enabled = true;
};

}  // namespace

Scenario load(std::string_view text, const std::string& name, const std::string& base_dir, Error& err) {
  err.clear();
  Loader l;
  l.file = name;
  l.base_dir = base_dir;
  try {
    if (text.size() > (64u << 20)) {
      Error e;
      e.file = name;
      e.message = "scenario text is larger than 64 MiB";
      throw LoadFailure{e};
    }
    l.load(std::string(text));
    return std::move(l.sc);
  } catch (const LoadFailure& f) {
    err = f.err;
  } catch (const YAML::Exception& ex) {
    err.file = name;
    if (ex.mark.line >= 0) {
      err.line = ex.mark.line + 1;
      err.column = ex.mark.column + 1;
    }
    err.message = "YAML error: " + ex.msg;
  } catch (const std::exception& ex) {
    err.file = name;
    err.message = std::string("unexpected error while loading: ") + ex.what();
  }
  if (err.message.empty()) err.message = "unknown error";
  return Scenario{};
}

}  // namespace detail

Scenario load_scenario(const std::string& path, Error& err) {
  err.clear();
  std::string text;
  try {
    text = detail::read_text_file(path, "", 64u << 20);
  } catch (const detail::LoadFailure& f) {
    err = f.err;
    err.message = "cannot open scenario file (missing or unreadable)";
    return Scenario{};
  }
  const std::string dir = std::filesystem::path(path).parent_path().string();
  return detail::load(text, path, dir, err);
}

Scenario load_scenario_from_string(std::string_view text, const std::string& name, Error& err,
                                   const std::string& base_dir) {
  return detail::load(text, name, base_dir, err);
}

Scenario load_default_scenario(Error& err) {
  return detail::load(default_scenario_text(), kDefaultScenarioName, {}, err);
}

}  // namespace derg::scenario
