#include "plot_style.hpp"

#include <cstdint>
#include <filesystem>
#include <map>
#include <vector>

namespace saunter::app::detail {
namespace {

using namespace okabe_ito;

// FNV-1a: a hash that is the same on every machine and build (std::hash is not).
std::uint64_t stable_hash(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

// Yellow is left out of lines and points: on white it is too faint.
const std::vector<const char*>& hashed_colours() {
  static const std::vector<const char*> c{orange, sky_blue, bluish_green, blue, vermillion, reddish_purple};
  return c;
}

std::string by_hash(const std::string& key) { return hashed_colours()[stable_hash(key) % hashed_colours().size()]; }

bool starts_with(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }

}  // namespace

std::string controller_colour(const std::string& c) {
  if (c == "passive") return black;
  if (starts_with(c, "energy-best")) return vermillion;
  if (starts_with(c, "energy")) return orange;
  if (starts_with(c, "policy")) return blue;
  if (starts_with(c, "linear")) return bluish_green;
  if (starts_with(c, "torque")) return reddish_purple;
  return by_hash(c);
}

std::string controller_label(const std::string& c) {
  for (const std::string prefix : {"policy:", "linear:"})
    if (starts_with(c, prefix)) return prefix + std::filesystem::path(c.substr(prefix.size())).filename().string();
  return c;
}

std::string preset_colour(const std::string& p) {
  static const std::map<std::string, const char*> fixed{
      {"ddpg", blue}, {"apex-2", orange}, {"apex-4", bluish_green}, {"apex-6", vermillion}};
  if (auto it = fixed.find(p); it != fixed.end()) return it->second;
  return by_hash(p);
}

std::string period_colour(long p) {
  static const std::map<long, const char*> fixed{{1, blue},           {2, vermillion}, {4, bluish_green},
                                                 {8, reddish_purple}, {16, orange},    {32, sky_blue}};
  if (auto it = fixed.find(p); it != fixed.end()) return it->second;
  return by_hash("period " + std::to_string(p));
}

std::string attractor_colour(long id) {
  static const char* cycle[kAttractorColours] = {blue, vermillion, bluish_green, reddish_purple, orange, sky_blue};
  const long k = id >= 1 ? (id - 1) % kAttractorColours : 0;
  return cycle[k];
}

std::string basin_label_colour(const std::string& label) {
  if (label == "walking") return yellow;
  if (label == "fell") return "#DDDDDD";
  if (label == "outside") return "#8C8C8C";
  if (label == "invalid") return black;
  return "#FFFFFF";
}

long rgb_value(const std::string& hex) { return std::stol(hex.substr(1), nullptr, 16); }

std::string axis_label(const std::string& column, const std::string& model) {
  const bool scaled = model == "simplest";
  const std::string rate = scaled ? " [rad/√(l/g)]" : " [rad/s]";
  const std::string time = scaled ? " [√(l/g)]" : " [s]";
  static const std::map<std::string, std::string> angles{
      {"theta1", "θ₁"}, {"theta2", "θ₂"}, {"theta", "θ"}, {"phi", "φ"}};
  static const std::map<std::string, std::string> rates{
      {"dtheta1", "θ̇₁"}, {"dtheta2", "θ̇₂"}, {"dtheta", "θ̇"}, {"dphi", "φ̇"}, {"omega", "ω"}};
  if (auto it = angles.find(column); it != angles.end()) return it->second + " [rad]";
  if (auto it = rates.find(column); it != rates.end()) return it->second + rate;
  static const std::map<std::string, std::string> fixed{
      {"slope", "slope φ [rad]"},
      {"step", "step k"},
      {"updates", "learner updates"},
      {"env_steps", "environment steps"},
      {"wall_time", "wall time [s]"},
      {"u", "hip torque u [N m]"},
      {"walk_u_rms", "walk effort u_rms [N m]"},
      {"gait_u_rms", "gait effort u_rms [N m]"},
      {"spectral_radius", "spectral radius ρ"},
      {"basin_fraction", "basin fraction"},
      {"fraction", "basin fraction"},
      {"lyapunov", "Lyapunov exponent λ [1/step]"},
      {"success_rate", "success rate"},
      {"success", "success rate"},
      {"period_estimate", "period [steps]"},
      {"hip_x", "hip x [m]"},
      {"hip_y", "hip y [m]"},
      {"step_length", "step length [m]"},
      {"energy_loss", "impact energy loss [J]"},
      {"mean_return", "mean return"},
  };
  if (column == "t" || column == "step_period" || column == "gait_period")
    return (column == "t" ? "time t" : column == "step_period" ? "step period" : "gait period") + time;
  if (auto it = fixed.find(column); it != fixed.end()) return it->second;
  return column;
}

}  // namespace saunter::app::detail
