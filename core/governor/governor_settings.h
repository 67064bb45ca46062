// The governor settings, one descriptor each: the keys of a scenario's `governor:` section and
// of `governor` lines in input files, in this order (a setting's index is its position). Every
// consumer reads this table: make_model()'s range checks, the YAML loader, input recording and
// replay (core/scenario/inputs.h), scenario saving and the sliders of the GUI, and the settings
// table of docs/scenario-format.md (a test checks that table against this one).
//
// Adding a setting: the field in GovernorConfig (governor_config.h) and one entry here.
//
// Entry 0, `enabled`, is the governor's on/off switch (sim::SimConfig::use_governor, not a
// GovernorConfig field); every other entry is one GovernorConfig field, in the struct's order.
#pragma once

#include "core/governor/governor_config.h"

#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <type_traits>

namespace derg::governor {

enum class SettingKind : std::uint8_t {
  Switch,  // `enabled`: value 0/1, held outside GovernorConfig
  Enum,    // value = index into `names`
  Bool,    // value 0/1
  Number,  // value in `unit`
};

// The bound a number has besides its interval (checked by make_model(), which knows the
// controller gains and vehicle limits).
enum class SettingBound : std::uint8_t {
  Interval,        // the interval only
  BelowSetting,    // the interval and strictly below the setting named `below`
  TwiceMinKd,      // lower end of the interval and strictly below 2·min(kd_xy, kd_z)
  HalfThrustSpan,  // lower end of the interval and strictly below (f_max − f_min)/2
  Integer,         // the interval and a whole number
};

struct SettingInterval {
  double lo = 0.0, hi = 0.0;
  bool lo_open = false, hi_open = false;
};

// A slider of the GUI's Controls panel: its span and printf format (label null: the name). The
// span follows the cross-field rule: a setting that must stay below another ends 0.01 under it,
// the other starts 0.01 above it.
struct SettingSlider {
  double lo = 0.0, hi = 0.0;
  const char* format = nullptr;  // null: no slider
  const char* label = nullptr;
};

struct Setting {
  const char* name = "";  // key in YAML and input files
  SettingKind kind = SettingKind::Number;
  double (*get)(const GovernorConfig&) = nullptr;  // value in the command encoding (null: Switch)
  void (*set)(GovernorConfig&, double) = nullptr;  // (null: Switch); the value must fit (setting_fits)
  const char* unit = "1";                          // doc unit; "bool" or "–" for the non-numbers
  SettingInterval interval;                        // Number: the range the loader accepts
  SettingBound bound = SettingBound::Interval;
  const char* below = nullptr;         // BelowSetting: the other setting's name
  const char* valid_text = nullptr;    // documented valid range when not the interval
  const char* meaning = "";            // one line
  const char* const* names = nullptr;  // Enum: value names
  int n_names = 0;
  const char* default_text = nullptr;  // documented default when not GovernorConfig{}'s
  SettingSlider slider;

  constexpr Setting ui(double lo, double hi, const char* format, const char* label = nullptr) const {
    Setting s = *this;
    s.slider = {lo, hi, format, label};
    return s;
  }
  constexpr Setting must_be_below(const char* other, const char* text) const {
    Setting s = *this;
    s.bound = SettingBound::BelowSetting;
    s.below = other;
    s.valid_text = text;
    return s;
  }
  constexpr Setting bounded(SettingBound b, const char* text) const {
    Setting s = *this;
    s.bound = b;
    s.valid_text = text;
    return s;
  }
  constexpr Setting valid(const char* text) const {
    Setting s = *this;
    s.valid_text = text;
    return s;
  }
  constexpr Setting default_is(const char* text) const {
    Setting s = *this;
    s.default_text = text;
    return s;
  }
};

namespace setting_detail {

template <auto M>
double get(const GovernorConfig& g) {
  using T = std::remove_cvref_t<decltype(g.*M)>;
  if constexpr (std::is_enum_v<T>) return static_cast<double>(static_cast<int>(g.*M));
  else if constexpr (std::is_same_v<T, bool>) return g.*M ? 1.0 : 0.0;
  else return g.*M;
}

template <auto M>
void set(GovernorConfig& g, double v) {
  using T = std::remove_cvref_t<decltype(g.*M)>;
  if constexpr (std::is_enum_v<T>) g.*M = static_cast<T>(static_cast<int>(v));
  else if constexpr (std::is_same_v<T, bool>) g.*M = v != 0.0;
  else g.*M = v;
}

constexpr SettingInterval closed(double lo, double hi) { return {lo, hi, false, false}; }
constexpr SettingInterval open_closed(double lo, double hi) { return {lo, hi, true, false}; }
constexpr SettingInterval closed_open(double lo, double hi) { return {lo, hi, false, true}; }
constexpr SettingInterval open(double lo, double hi) { return {lo, hi, true, true}; }

constexpr Setting number(const char* name, double (*g)(const GovernorConfig&), void (*s)(GovernorConfig&, double),
                         const char* unit, SettingInterval r, const char* meaning) {
  Setting x;
  x.name = name;
  x.kind = SettingKind::Number;
  x.get = g;
  x.set = s;
  x.unit = unit;
  x.interval = r;
  x.meaning = meaning;
  return x;
}

constexpr Setting flag(const char* name, double (*g)(const GovernorConfig&), void (*s)(GovernorConfig&, double),
                       const char* meaning) {
  Setting x;
  x.name = name;
  x.kind = g ? SettingKind::Bool : SettingKind::Switch;
  x.get = g;
  x.set = s;
  x.unit = "bool";
  x.meaning = meaning;
  return x;
}

template <std::size_t N>
constexpr Setting choice(const char* name, double (*g)(const GovernorConfig&), void (*s)(GovernorConfig&, double),
                         const std::array<const char*, N>& names, const char* meaning) {
  Setting x;
  x.name = name;
  x.kind = SettingKind::Enum;
  x.get = g;
  x.set = s;
  x.unit = "–";
  x.names = names.data();
  x.n_names = static_cast<int>(N);
  x.meaning = meaning;
  return x;
}

}  // namespace setting_detail

// The field's name as key, its getter and setter.
#define DERG_GOVERNOR_FIELD(m)                                      \
#m, &::derg::governor::setting_detail::get < &GovernorConfig::m>, \
      &::derg::governor::setting_detail::set < &GovernorConfig::m>

// One entry per setting, one line each (long lines kept: the table reads as a table):
//   number(DERG_GOVERNOR_FIELD(member), unit, interval the loader accepts, meaning)
//   flag(DERG_GOVERNOR_FIELD(member), meaning)      choice(DERG_GOVERNOR_FIELD(member), names, meaning)
// then, as needed: .must_be_below(other, valid) or .bounded(bound, valid) for a cross-field
// bound, .valid(text) for the documented range alone, .default_is(text) for the documented
// default, .ui(lo, hi, format[, label]) for a GUI slider.
namespace setting_detail {
// clang-format off
inline constexpr std::array kTable{
  flag("enabled", nullptr, nullptr, "false: direct mode, applied reference = target"),
  choice(DERG_GOVERNOR_FIELD(dsm), kDsmTypeNames, "DSM family (§3)"),
  choice(DERG_GOVERNOR_FIELD(protocol), kProtocolNames, "exchange protocol (§6, §7)"),
  number(DERG_GOVERNOR_FIELD(kappa), "m/s", open_closed(0, 10), "κ, normalised DSM gain ≈ max reference speed (§3.1)").ui(0.05, 5.0, "%.2f m/s"),
  number(DERG_GOVERNOR_FIELD(rho_max), "1", closed(1, 10), "cap on ‖ρ‖"),
  number(DERG_GOVERNOR_FIELD(dsm_length), "m", open_closed(0, 10), "normalising length of distance-type DSM terms"),
  number(DERG_GOVERNOR_FIELD(epsilon), "1", open(0, 1), "ε of the traditional Lyapunov P (§3.2)"),
  number(DERG_GOVERNOR_FIELD(lyap_decay), "1/s", closed(0, 100), "decay μ imposed on the optimal P (§3.3)").bounded(SettingBound::TwiceMinKd, "[0, 2·min(kd_xy, kd_z))"),
  number(DERG_GOVERNOR_FIELD(motor_torque_reserve), "N", closed_open(0, 100), "per-motor thrust kept for torques (§4.4)").bounded(SettingBound::HalfThrustSpan, "[0, (f_max − f_min)/2)"),
  number(DERG_GOVERNOR_FIELD(eta), "m", open_closed(0, 1), "η, attraction smoothing radius (§2.1)").ui(0.005, 0.5, "%.3f m"),
  number(DERG_GOVERNOR_FIELD(zeta_w), "m", open_closed(0, 5), "ζ_w, wall influence margin: repulsion starts here (§2.2)").valid("(delta_w, 5]").ui(0.0, 2.0, "%.2f m"),
  number(DERG_GOVERNOR_FIELD(delta_w), "m", open(0, 5), "δ_w, wall static margin: closest approach of v (§2.2)").must_be_below("zeta_w", "(0, zeta_w)").ui(0.005, 5.0, "%.3f m"),
  number(DERG_GOVERNOR_FIELD(zeta_o), "m", open_closed(0, 5), "ζ_o, cylinder influence margin (§2.3)").valid("(delta_o, 5]"),
  number(DERG_GOVERNOR_FIELD(delta_o), "m", open(0, 5), "δ_o, cylinder static margin (§2.3)").must_be_below("zeta_o", "(0, zeta_o)"),
  number(DERG_GOVERNOR_FIELD(alpha_o), "1", closed(0, 1), "α_o, cylinder circulation gain (§2.3)").ui(0.0, 1.0, "%.2f"),
  number(DERG_GOVERNOR_FIELD(zeta_a), "m", open_closed(0, 5), "ζ_a, agent influence margin (§2.4)").valid("(delta_a, 5]").ui(0.0, 2.0, "%.2f m"),
  number(DERG_GOVERNOR_FIELD(delta_a), "m", open(0, 5), "δ_a, agent static margin (§2.4)").must_be_below("zeta_a", "(0, zeta_a)").ui(0.005, 5.0, "%.3f m"),
  number(DERG_GOVERNOR_FIELD(alpha_a), "1", closed(0, 1), "α_a, agent circulation gain: the roundabout (§2.4)").ui(0.0, 1.0, "%.2f"),
  number(DERG_GOVERNOR_FIELD(sphere_radius), "m", open_closed(0, 2), "S of the sphere protocol (§6.1; adaptive: the largest, §6.4)").ui(0.02, 1.0, "%.2f m", "S"),
  number(DERG_GOVERNOR_FIELD(tube_radius_max), "m", open_closed(0, 2), "S⊥_max, cap on the tube radius of the tube protocol (§7)").ui(0.02, 1.0, "%.2f m", "S_perp_max"),
  flag(DERG_GOVERNOR_FIELD(agent_xy_only), "agent distance in xy only"),
  number(DERG_GOVERNOR_FIELD(agent_z_scale), "1", closed(1, 10), "vertical distances divided by this in the agent metric"),
  number(DERG_GOVERNOR_FIELD(pred_horizon), "s", closed(0.05, 10), "prediction horizon T (trajectory DSM, §3.5)"),
  number(DERG_GOVERNOR_FIELD(pred_dt), "s", closed(0.0005, 0.05), "prediction step"),
  number(DERG_GOVERNOR_FIELD(neighbour_timeout), "s", open_closed(0, 100), "a message older than this is stale (§6.3)").default_is("`channel.timeout`"),
  number(DERG_GOVERNOR_FIELD(neighbour_growth), "1", closed(1, 10), "growth factor of a stale neighbour's tube (§6.3)"),
  flag(DERG_GOVERNOR_FIELD(sphere_adaptive), "spheres: broadcast the own level ball, at most S, with a pair DSM (§6.4)"),
  number(DERG_GOVERNOR_FIELD(error_position), "m", closed(0, 0.1), "bound on the position measurement error the margins cover (robustness §4)").ui(0.0, 0.1, "%.3f m"),
  number(DERG_GOVERNOR_FIELD(error_velocity), "m/s", closed(0, 1), "bound on the velocity measurement error the margins cover (robustness §4)").ui(0.0, 0.5, "%.3f m/s"),
  choice(DERG_GOVERNOR_FIELD(agent_field), kAgentFieldNames, "agent field: slide along neighbours, or the classic repulsion (§2.6)"),
  flag(DERG_GOVERNOR_FIELD(model_margin_auto), "cover the measured model gap of the Crazyflie's full loop; refuse configurations outside its envelope and other vehicle types (robustness §5)"),
  number(DERG_GOVERNOR_FIELD(model_margin), "m", closed(0, 0.3), "μ_model, deviation of the full quadrotor loop from the linear model the margins cover (robustness §5)").ui(0.0, 0.3, "%.3f m"),
  number(DERG_GOVERNOR_FIELD(invariance_vertices), "1", closed(8, 128), "vertex pairs N of the invariant polygons of the invariance DSM (§3.4)").bounded(SettingBound::Integer, "integers in [8, 128]"),
  number(DERG_GOVERNOR_FIELD(alpha_m), "1", closed(0, 1), "α_m, mover circulation gain: round a person or hand-flown drone, not ahead of it (§15)").ui(0.0, 1.0, "%.2f"),
};
// clang-format on
}  // namespace setting_detail

#undef DERG_GOVERNOR_FIELD

inline constexpr const auto& kSettings = setting_detail::kTable;
inline constexpr std::size_t kSettingCount = kSettings.size();
inline constexpr std::array<const char*, kSettingCount> kSettingNames = [] {
  std::array<const char*, kSettingCount> a{};
  for (std::size_t i = 0; i < kSettingCount; ++i) a[i] = kSettings[i].name;
  return a;
}();

// Index of a setting by name, -1 when unknown.
constexpr int setting_index(std::string_view name) {
  for (std::size_t i = 0; i < kSettingCount; ++i)
    if (name == kSettings[i].name) return static_cast<int>(i);
  return -1;
}

// Shortest decimal text that reads back to the same double.
inline std::string setting_number_text(double x) {
  char buf[40];
  auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

// "(0, 10]" of an interval (numbers in %g style: 0.0005, not 5e-04).
inline std::string interval_text(const SettingInterval& r) {
  auto g = [](double x) {
    char buf[40];
    auto res = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::general);
    return std::string(buf, res.ptr);
  };
  std::string s(r.lo_open ? "(" : "[");
  s += g(r.lo);
  s += ", ";
  s += g(r.hi);
  s += r.hi_open ? ')' : ']';
  return s;
}

inline bool in_interval(const SettingInterval& r, double x) {
  return std::isfinite(x) && (r.lo_open ? x > r.lo : x >= r.lo) && (r.hi_open ? x < r.hi : x <= r.hi);
}

// "a, b, c" of an enum's names.
inline std::string names_text(const Setting& s, const char* sep = ", ") {
  std::string o;
  for (int j = 0; j < s.n_names; ++j) {
    if (j) o += sep;
    o += s.names[j];
  }
  return o;
}

// The valid range as documented (and as make_model() reports it).
inline std::string valid_text(const Setting& s) {
  switch (s.kind) {
    case SettingKind::Switch:
    case SettingKind::Bool:
      return "";
    case SettingKind::Enum:
      return names_text(s);
    case SettingKind::Number:
      break;
  }
  return s.valid_text ? s.valid_text : interval_text(s.interval);
}

// Whether `value` has the setting's type (an enum index, 0/1, a finite number); the setting's
// range is make_model()'s to check.
inline bool setting_fits(const Setting& s, double value) {
  if (!std::isfinite(value)) return false;
  switch (s.kind) {
    case SettingKind::Switch:
    case SettingKind::Bool:
      return value == 0.0 || value == 1.0;
    case SettingKind::Enum:
      return value == std::floor(value) && value >= 0 && value < s.n_names;
    case SettingKind::Number:
      return true;
  }
  return false;
}

// A value in the text of files: true/false, an enum name or the shortest number.
inline std::string setting_value_text(const Setting& s, double value) {
  if (s.kind == SettingKind::Switch || s.kind == SettingKind::Bool) return value != 0.0 ? "true" : "false";
  const int i = static_cast<int>(value);
  if (s.kind == SettingKind::Enum && i >= 0 && i < s.n_names) return s.names[i];
  return setting_number_text(value);
}

}  // namespace derg::governor
