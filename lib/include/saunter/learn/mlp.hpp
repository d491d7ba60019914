#pragma once
/// A multilayer perceptron in single precision on Eigen, with batched forward and backward passes
/// (columns are samples, so every layer is one matrix product), optional layer normalisation on the
/// hidden layers, and all parameters in one flat vector (for Adam, soft target updates and
/// parameter-space noise). Converts to and from the double-precision policy file format.
#include <cstdint>
#include <iosfwd>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "saunter/control/policy_network.hpp"
#include "saunter/learn/seed_sequence.hpp"

namespace saunter::learn {

using Matrix = Eigen::MatrixXf;
using Vector = Eigen::VectorXf;

struct MlpSpec {
  int inputs = 1;
  std::vector<int> hidden{64, 64};
  int outputs = 1;
  Activation hidden_activation = Activation::relu;
  Activation output_activation = Activation::linear;
  bool layer_norm = false;        ///< on every hidden layer, between the affine map and the activation
  double final_init = 3e-3;       ///< last layer drawn from U(-final_init, final_init) (Lillicrap et al.)
  void validate() const;          ///< throws std::invalid_argument naming the field
};

/// Per-call buffers of a forward pass, kept for the backward pass. One per thread and network use.
struct MlpWorkspace {
  std::vector<Matrix> pre;        ///< affine outputs z = W a + b, per layer
  std::vector<Matrix> normed;     ///< layer-normalised z (layer-norm layers only)
  std::vector<Eigen::RowVectorXf> inv_std;
  std::vector<Matrix> act;        ///< act[0] = input, act[i+1] = output of layer i
  Matrix delta, delta_prev;       ///< backward scratch
};

class Mlp {
 public:
  Mlp() = default;
  /// Fan-in uniform initialisation U(-1/sqrt(in), 1/sqrt(in)) of hidden layers, zero biases,
  /// unit layer-norm gains; the last layer from U(-final_init, final_init).
  Mlp(const MlpSpec& spec, Rng& rng);

  const MlpSpec& spec() const { return spec_; }
  int layers() const { return static_cast<int>(layout_.size()); }
  int inputs() const { return spec_.inputs; }
  int outputs() const { return spec_.outputs; }
  Eigen::Index parameter_count() const { return theta_.size(); }
  /// Flat parameters, per layer: weights (column-major, out x in), bias, then layer-norm gain and bias.
  Vector& parameters() { return theta_; }
  const Vector& parameters() const { return theta_; }

  /// Outputs (outputs x B) for inputs x (inputs x B); ws keeps what backward() needs.
  const Matrix& forward(const Eigen::Ref<const Matrix>& x, MlpWorkspace& ws) const;
  /// Given dL/dy (outputs x B) for the last forward() on ws: adds dL/dtheta to *grad (if given,
  /// sized parameter_count()) and writes dL/dx (inputs x B) to *dx (if given).
  void backward(const Eigen::Ref<const Matrix>& dy, MlpWorkspace& ws, Vector* grad, Matrix* dx) const;

  /// As a policy layer list (double precision); the caller fills inputs, scales and u_max.
  std::vector<DenseLayer> to_layers() const;
  /// From a policy's layers; throws std::invalid_argument if they are not an MLP of this kind.
  static Mlp from_layers(const std::vector<DenseLayer>& layers, double ln_eps_expected = 1e-5);

  /// One checkpoint section tagged `tag` (4 characters: the network's role, e.g. "ACTR"); see
  /// util/binary_codec.hpp. load() throws std::invalid_argument naming the section on a truncated,
  /// corrupt or foreign stream.
  void save(std::ostream& os, std::string_view tag) const;
  static Mlp load(std::istream& is, std::string_view tag);

 private:
  struct Layout {
    int in = 0, out = 0;
    Eigen::Index w = 0, b = 0, gain = -1, beta = -1;  ///< offsets into theta_
    bool layer_norm = false;
    Activation activation = Activation::linear;
  };
  void build_layout();
  Eigen::Map<const Matrix> W(const Layout& L) const { return {theta_.data() + L.w, L.out, L.in}; }
  Eigen::Map<const Vector> segment(Eigen::Index off, int n) const { return {theta_.data() + off, n}; }

  MlpSpec spec_;
  std::vector<Layout> layout_;
  Vector theta_;
};

/// Flat views used by soft target updates: target <- tau * source + (1 - tau) * target.
void soft_update(Mlp& target, const Mlp& source, double tau);

}  // namespace saunter::learn
