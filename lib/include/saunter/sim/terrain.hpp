#pragma once
/// Rough terrain: the slope of every step of a walk. The slope of step k is drawn before step k and
/// holds from the impact that begins the step to the impact that ends it. The section state is
/// measured from the slope normal and carries over unchanged at an impact onto a new slope (the
/// ground turns under the new stance contact; rates are kept), which is the convention of Byl and
/// Tedrake's rough-terrain step maps and of the rimless wheel's analytic map.
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace saunter {

/// A terrain family, as given by --terrain (docs/metastability.md):
///   flat                      every step at the command's slope (the default);
///   normal:mean=M,sd=S        each step's slope drawn independently from N(M, S^2);
///   uniform:lo=A,hi=B         ... from U(A, B);
///   ar1:mean=M,sd=S,rho=R     correlated: s_k = M + R (s_{k-1} - M) + S sqrt(1 - R^2) e_k, s_0 ~ N(M, S^2)
///                             (S is the stationary spread);
///   file:PATH                 a recorded profile: a CSV of slopes, one per step.
/// mean may be left out (the command's slope). Slopes at or below zero are allowed: there the walker
/// falls or stops, an outcome of the physics.
struct Terrain {
  enum class Kind { flat, normal, uniform, ar1, file };
  Kind kind = Kind::flat;
  double mean = 0.0;       ///< normal, ar1: mean slope [rad] (the command's slope unless given)
  bool mean_given = false; ///< false: mean is the command's slope (resolve())
  double sd = 0.0;         ///< normal, ar1: standard deviation [rad], >= 0
  double lo = 0.0, hi = 0.0;  ///< uniform: bounds [rad], lo <= hi
  double rho = 0.0;        ///< ar1: step-to-step correlation, in (-1, 1)
  std::string path;        ///< file: the profile
  std::vector<double> profile;  ///< file: the slopes read from path [rad]
  bool wrap = false;       ///< file: a walk longer than the profile starts it again

  /// Parses a --terrain value and, for file:PATH, reads the whole profile. `need_sd`: false where
  /// the spread comes from elsewhere (a list of roughness values). Bad input throws OptionError
  /// naming "terrain" (or "terrain_file" for the profile's content) and what is allowed.
  static Terrain parse(const std::string& text, bool need_sd = true);
  /// The same terrain with mean set to `slope` unless it was given.
  Terrain resolve(double slope) const;
  /// The same family with another spread (normal, ar1: sd; uniform: half width about the middle).
  Terrain with_roughness(double roughness) const;

  bool flat() const { return kind == Kind::flat; }
  /// Slopes independent from step to step (flat, normal, uniform): a Markov chain on the section.
  bool independent() const { return kind == Kind::flat || kind == Kind::normal || kind == Kind::uniform; }
  /// The roughness of the family: sd (normal, ar1), (hi - lo) / sqrt(12) (uniform), 0 (flat), the
  /// profile's sample standard deviation (file).
  double roughness() const;
  /// The mean slope a controller without preview assumes [rad] (flat: `slope`).
  double mean_slope(double slope) const;
  /// Throws OptionError("steps") if a walk of `steps` steps runs past a profile that does not wrap.
  void check_length(long steps) const;

  /// Canonical spelling, as parse() reads it back ("normal:mean=0.078,sd=0.01").
  std::string str() const;
  /// For meta.json: kind, its parameters, the profile's path and length.
  nlohmann::json json() const;

  /// Quadrature of the one-step slope distribution of an independent terrain: n nodes (Gauss-Hermite
  /// for normal, Gauss-Legendre for uniform; flat: one node) with weights summing to 1. Throws
  /// OptionError("terrain") for ar1 and file, whose slopes are not independent.
  struct Node {
    double slope = 0.0, weight = 0.0;
  };
  std::vector<Node> quadrature(int n) const;
};

/// The slopes of one walk, drawn on demand: step k's slope is the same for a walk `walk` of a run
/// `seed` however the walks are split among threads, lanes or ranks (a counter-based stream per walk).
class TerrainStream {
 public:
  /// `terrain` resolved (its mean set); `slope`: the flat terrain's slope.
  TerrainStream(const Terrain& terrain, double slope, std::uint64_t seed = 0, std::uint64_t walk = 0);
  /// The stream keeps a reference to its terrain (a profile is not copied per walk): never a temporary.
  TerrainStream(Terrain&&, double, std::uint64_t = 0, std::uint64_t = 0) = delete;
  /// The slope of the next step [rad].
  double next();
  /// Steps drawn so far.
  long drawn() const { return k_; }

 private:
  double uniform01();  // (0, 1), from the top 53 bits
  double gaussian();   // standard normal (Box-Muller, the same on every standard library)

  const Terrain* t_;
  double slope_;
  std::uint64_t state_;
  long k_ = 0;
  double prev_ = 0.0;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace saunter
