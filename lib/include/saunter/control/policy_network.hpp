#pragma once
/// A hip-torque policy as a small multilayer perceptron, with its JSON file format
/// (docs/policy-format.md): readable with Python's json module alone, written by `saunter train`.
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace saunter {

enum class Activation { linear, relu, tanh };
std::string to_string(Activation a);

struct DenseLayer {
  Eigen::MatrixXd weights;  ///< out x in
  Eigen::VectorXd bias;     ///< out
  Activation activation = Activation::linear;
  bool layer_norm = false;  ///< normalise the pre-activation over the layer's units, then gain/bias
  Eigen::VectorXd ln_gain, ln_bias;
  double ln_eps = 1e-5;
};

struct PolicyNetwork {
  static constexpr int kFormatVersion = 1;
  std::string model;                 ///< the model it was made for (checked on use)
  std::vector<std::string> inputs;   ///< section coordinate names, then "slope"
  Eigen::VectorXd input_offset;      ///< normalised input = (x - offset) .* scale
  Eigen::VectorXd input_scale;
  std::vector<DenseLayer> layers;    ///< the last has one output
  double output_scale = 1.0;         ///< u = output_scale * (last layer's output), then clamped
  double u_max = 1.0;                ///< |u| <= u_max
  nlohmann::json training = nlohmann::json::object();  ///< free-form training record

  /// Shapes, finiteness, positive scales; throws std::invalid_argument naming the problem.
  void validate() const;
  nlohmann::json to_json() const;
  /// `where` prefixes error messages (e.g. the file name).
  static PolicyNetwork from_json(const nlohmann::json& j, const std::string& where);
  static PolicyNetwork load(const std::filesystem::path& file);
  void save(const std::filesystem::path& file) const;

  /// Torque for the raw input x (unclamped by u_max: see clamp_torque), and optionally du/dx.
  double evaluate(const Eigen::VectorXd& x, Eigen::VectorXd* gradient = nullptr) const;
  double clamp_torque(double u) const { return u > u_max ? u_max : (u < -u_max ? -u_max : u); }
};

}  // namespace saunter
