#pragma once
/// A direction in a model's parameter space: the second parameter of a two-parameter study, one
/// named parameter or a linear relation among several (the foot radius r with the leg length held,
/// l2 = l2_0 - (r - r_0), l1 = l1_0 - (r - r_0): "r,l2:-1,l1:-1").
#include <string>
#include <utility>
#include <vector>

namespace saunter {

/// Weights of the named model parameters per unit of the study parameter t: parameter i moves by
/// weights[i].second * dt. The first entry is the parameter the study reports; its weight is 1.
struct ParameterDirection {
  std::vector<std::pair<std::string, double>> weights;

  /// The reported parameter's name (the first entry).
  const std::string& name() const { return weights.front().first; }
  /// "r" or "r,l2:-1,l1:-1". Throws std::invalid_argument naming the text: empty, a name given
  /// twice, a weight that is not a finite number, or a first weight other than 1.
  static ParameterDirection parse(const std::string& text);
  /// The text parse() reads back (shortest decimals).
  std::string str() const;
  /// Throws std::invalid_argument if a name is not in `allowed` (the message names the parameter,
  /// the model and the allowed names) or if a name is given twice.
  void check_names(const std::vector<std::string>& allowed, const std::string& model_name) const;
};

}  // namespace saunter
