#include "saunter/sim/terrain.hpp"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include <Eigen/Eigenvalues>
#include <nlohmann/json.hpp>

#include "saunter/util/format.hpp"
#include "saunter/util/option_error.hpp"
#include "saunter/util/parse_number.hpp"
#include "saunter/util/seed_mix.hpp"

namespace saunter {
namespace {

constexpr double kHalfPi = 1.5707963267948966;

constexpr const char* kForms =
    "flat, normal:mean=M,sd=S, uniform:lo=A,hi=B, ar1:mean=M,sd=S,rho=R or file:PATH (mean defaults to {slope})";

// The key=value list after "kind:", every key in `allowed`, the `required` ones present.
std::map<std::string, double> terrain_keys(const std::string& text, const std::string& list,
                                           const std::vector<std::string>& allowed,
                                           const std::vector<std::string>& required) {
  std::map<std::string, double> kv;
  for (const std::string& item : list.empty() ? std::vector<std::string>{} : split_commas(list)) {
    const std::size_t eq = item.find('=');
    require_option(eq != std::string::npos && eq > 0, "terrain", text, "'" + item + "' is not key=value");
    const std::string key = item.substr(0, eq), value = item.substr(eq + 1);
    require_option(!kv.count(key), "terrain", text, key + " is given twice");
    try {
      kv[key] = parse_double(value, "terrain");
    } catch (const OptionError& e) {
      throw OptionError("terrain", text, key + ": " + e.reason());
    }
  }
  std::string names;
  for (const auto& a : allowed) names += (names.empty() ? "" : ", ") + a;
  for (const auto& [k, v] : kv) {
    bool ok = false;
    for (const auto& a : allowed) ok = ok || a == k;
    require_option(ok, "terrain", text, "unknown key " + k + " (allowed: " + names + ")");
  }
  for (const auto& r : required) require_option(kv.count(r) > 0, "terrain", text, "needs " + r + "=...");
  return kv;
}

std::string trimmed(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

// A profile: one slope per line; an optional first line "slope"; blank lines and # comments skipped.
std::vector<double> read_profile(const std::string& text, const std::string& path) {
  std::error_code ec;
  require_option(!path.empty(), "terrain", text, "file: needs a path (file:PATH)");
  require_option(std::filesystem::is_regular_file(path, ec), "terrain", text,
                 std::filesystem::exists(path, ec) ? "the profile is not a regular file" : "the profile does not exist");
  std::ifstream in(path, std::ios::binary);
  require_option(static_cast<bool>(in), "terrain", text, "the profile cannot be read");
  std::vector<double> slopes;
  std::string line;
  long n = 0;
  bool seen_data = false;
  while (std::getline(in, line)) {
    ++n;
    const std::string field = trimmed(line);
    if (field.empty() || field[0] == '#') continue;
    if (!seen_data && slopes.empty() && field == "slope") {
      seen_data = true;
      continue;
    }
    seen_data = true;
    try {
      slopes.push_back(parse_double(field, "terrain"));
      if (std::abs(slopes.back()) >= kHalfPi) throw OptionError("terrain", "", "'" + field + "' is not a slope in (-pi/2, pi/2) rad");
    } catch (const OptionError& e) {
      throw OptionError("terrain", text, "profile line " + std::to_string(n) + ": " + e.reason() +
                                             " (one slope in rad per line, an optional header 'slope')");
    }
  }
  require_option(in.eof(), "terrain", text, "the profile cannot be read");
  require_option(!slopes.empty(), "terrain", text, "the profile has no slopes (one slope in rad per line)");
  return slopes;
}

// Gauss quadrature from the symmetric Jacobi matrix of the orthogonal polynomials (Golub-Welsch):
// nodes are its eigenvalues, weights the squared first components of its eigenvectors.
std::vector<Terrain::Node> golub_welsch(int n, double (*offdiag)(int), double centre, double scale) {
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(n, n);
  for (int i = 1; i < n; ++i) J(i, i - 1) = J(i - 1, i) = offdiag(i);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(J);
  std::vector<Terrain::Node> nodes(static_cast<std::size_t>(n));
  double total = 0.0;
  for (int i = 0; i < n; ++i) total += es.eigenvectors()(0, i) * es.eigenvectors()(0, i);
  for (int i = 0; i < n; ++i) {
    const double v = es.eigenvectors()(0, i);
    nodes[static_cast<std::size_t>(i)] = {centre + scale * es.eigenvalues()(i), v * v / total};
  }
  return nodes;
}

}  // namespace

Terrain Terrain::parse(const std::string& text, bool need_sd) {
  Terrain t;
  const auto colon = text.find(':');
  const std::string kind = text.substr(0, colon);
  const std::string rest = colon == std::string::npos ? "" : text.substr(colon + 1);
  if (kind == "flat") {
    require_option(colon == std::string::npos, "terrain", text, "flat takes no parameters");
    return t;
  }
  if (kind == "file") {
    t.kind = Kind::file;
    t.path = rest;
    t.profile = read_profile(text, rest);
    return t;
  }
  require_option(kind == "normal" || kind == "uniform" || kind == "ar1", "terrain", text,
                 "unknown terrain; allowed: " + std::string(kForms));
  std::vector<std::string> required;
  if (kind == "uniform") {
    t.kind = Kind::uniform;
    const auto kv = terrain_keys(text, rest, {"lo", "hi"}, {"lo", "hi"});
    t.lo = kv.at("lo"), t.hi = kv.at("hi");
    require_option(t.lo <= t.hi, "terrain", text, "needs lo <= hi");
    require_option(-kHalfPi < t.lo && t.hi < kHalfPi, "terrain", text, "needs lo and hi in (-pi/2, pi/2) rad");
    return t;
  }
  t.kind = kind == "normal" ? Kind::normal : Kind::ar1;
  if (need_sd) required.push_back("sd");
  if (t.kind == Kind::ar1) required.push_back("rho");
  const auto kv = t.kind == Kind::ar1 ? terrain_keys(text, rest, {"mean", "sd", "rho"}, required)
                                      : terrain_keys(text, rest, {"mean", "sd"}, required);
  if (kv.count("mean")) t.mean = kv.at("mean"), t.mean_given = true;
  if (kv.count("sd")) t.sd = kv.at("sd");
  require_option(std::abs(t.mean) < kHalfPi, "terrain", text, "needs a mean slope in (-pi/2, pi/2) rad");
  require_option(t.sd >= 0.0, "terrain", text, "needs sd >= 0");
  require_option(t.sd <= 1.0, "terrain", text, "needs sd <= 1 rad (a slope is an angle in (-pi/2, pi/2))");
  if (t.kind == Kind::ar1) {
    t.rho = kv.at("rho");
    require_option(t.rho > -1.0 && t.rho < 1.0, "terrain", text, "needs rho in (-1, 1)");
  }
  return t;
}

Terrain Terrain::resolve(double slope) const {
  Terrain t = *this;
  if (!t.mean_given) t.mean = slope;
  return t;
}

Terrain Terrain::with_roughness(double r) const {
  require_option(std::isfinite(r) && r >= 0.0 && r <= 1.0, "roughness", format_g(r), "must be in [0, 1] rad");
  Terrain t = *this;
  switch (kind) {
    case Kind::normal:
    case Kind::ar1: t.sd = r; break;
    case Kind::uniform: {
      const double mid = 0.5 * (lo + hi), half = r * std::sqrt(3.0);
      t.lo = mid - half, t.hi = mid + half;
      break;
    }
    case Kind::flat:
    case Kind::file: throw OptionError("terrain", str(), "a list of roughness values needs normal, uniform or ar1");
  }
  return t;
}

double Terrain::roughness() const {
  switch (kind) {
    case Kind::flat: return 0.0;
    case Kind::normal:
    case Kind::ar1: return sd;
    case Kind::uniform: return (hi - lo) / std::sqrt(12.0);
    case Kind::file: {
      const double m = mean_slope(0.0);
      double s = 0.0;
      for (double v : profile) s += (v - m) * (v - m);
      return profile.size() > 1 ? std::sqrt(s / static_cast<double>(profile.size() - 1)) : 0.0;
    }
  }
  return 0.0;
}

double Terrain::mean_slope(double slope) const {
  switch (kind) {
    case Kind::flat: return slope;
    case Kind::normal:
    case Kind::ar1: return mean_given ? mean : slope;
    case Kind::uniform: return 0.5 * (lo + hi);
    case Kind::file: {
      double m = 0.0;
      for (double v : profile) m += v;
      return m / static_cast<double>(profile.size());
    }
  }
  return slope;
}

void Terrain::check_length(long steps) const {
  if (kind != Kind::file || wrap) return;
  require_option(steps <= static_cast<long>(profile.size()), "steps", std::to_string(steps),
                 "runs past the terrain profile " + path + " (" + std::to_string(profile.size()) +
                     " slopes); give {terrain_wrap} to repeat it");
}

std::string Terrain::str() const {
  // Shortest text that reads back to the same double (0.005, not 0.0050000000000000001).
  const auto g = [](double v) {
    char buf[32];
    const auto res = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, res.ptr);
  };
  switch (kind) {
    case Kind::flat: return "flat";
    case Kind::normal: return "normal:" + (mean_given ? "mean=" + g(mean) + "," : std::string()) + "sd=" + g(sd);
    case Kind::uniform: return "uniform:lo=" + g(lo) + ",hi=" + g(hi);
    case Kind::ar1:
      return "ar1:" + (mean_given ? "mean=" + g(mean) + "," : std::string()) + "sd=" + g(sd) + ",rho=" + g(rho);
    case Kind::file: return "file:" + path;
  }
  return "flat";
}

nlohmann::json Terrain::json() const {
  nlohmann::json j;
  j["spec"] = str();
  switch (kind) {
    case Kind::flat: j["kind"] = "flat"; break;
    case Kind::normal:
      j["kind"] = "normal", j["sd"] = sd;
      if (mean_given) j["mean"] = mean;
      break;
    case Kind::uniform: j["kind"] = "uniform", j["lo"] = lo, j["hi"] = hi; break;
    case Kind::ar1:
      j["kind"] = "ar1", j["sd"] = sd, j["rho"] = rho;
      if (mean_given) j["mean"] = mean;
      break;
    case Kind::file: j["kind"] = "file", j["path"] = path, j["slopes"] = profile.size(), j["wrap"] = wrap; break;
  }
  return j;
}

std::vector<Terrain::Node> Terrain::quadrature(int n) const {
  require_option(n >= 1 && n <= 256, "terrain_nodes", std::to_string(n), "must be in [1, 256]");
  switch (kind) {
    case Kind::flat: return {{mean, 1.0}};
    case Kind::normal:
      if (sd == 0.0) return {{mean, 1.0}};
      // Probabilists' Hermite polynomials: b_i = sqrt(i).
      return golub_welsch(n, [](int i) { return std::sqrt(static_cast<double>(i)); }, mean, sd);
    case Kind::uniform:
      if (lo == hi) return {{lo, 1.0}};
      // Legendre polynomials on [-1, 1]: b_i = i / sqrt(4 i^2 - 1).
      return golub_welsch(
          n, [](int i) { return i / std::sqrt(4.0 * i * i - 1.0); }, 0.5 * (lo + hi), 0.5 * (hi - lo));
    case Kind::ar1:
    case Kind::file: break;
  }
  throw OptionError("terrain", str(), "the Markov chain needs slopes independent from step to step (flat, normal, uniform)");
}

TerrainStream::TerrainStream(const Terrain& terrain, double slope, std::uint64_t seed, std::uint64_t walk)
    : t_(&terrain), slope_(slope), state_(derive_seed(seed, walk)) {}

double TerrainStream::uniform01() {
  state_ += 0x9e3779b97f4a7c15ULL;
  // mix_seed adds its own constant first; the counter keeps draws of one walk independent.
  return (static_cast<double>(mix_seed(state_) >> 11) + 0.5) * 0x1.0p-53;
}

double TerrainStream::gaussian() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  const double u1 = uniform01(), u2 = uniform01();
  const double r = std::sqrt(-2.0 * std::log(u1)), a = 2.0 * 3.14159265358979323846 * u2;
  spare_ = r * std::sin(a), has_spare_ = true;
  return r * std::cos(a);
}

double TerrainStream::next() {
  const Terrain& t = *t_;
  const long k = k_++;
  switch (t.kind) {
    case Terrain::Kind::flat: return slope_;
    case Terrain::Kind::normal: return t.mean + t.sd * gaussian();
    case Terrain::Kind::uniform: return t.lo + (t.hi - t.lo) * uniform01();
    case Terrain::Kind::ar1:
      prev_ = k == 0 ? t.mean + t.sd * gaussian()
                     : t.mean + t.rho * (prev_ - t.mean) + t.sd * std::sqrt(1.0 - t.rho * t.rho) * gaussian();
      return prev_;
    case Terrain::Kind::file: {
      const auto n = static_cast<long>(t.profile.size());
      if (k >= n && !t.wrap) throw OptionError("steps", std::to_string(k + 1), "runs past the terrain profile " + t.path);
      return t.profile[static_cast<std::size_t>(k % n)];
    }
  }
  return slope_;
}

}  // namespace saunter
