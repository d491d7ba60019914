#include "saunter/learn/mlp.hpp"

#include <cmath>
#include <istream>
#include <ostream>
#include <stdexcept>
#include <string>

#include "saunter/util/binary_codec.hpp"

namespace saunter::learn {

namespace {

constexpr float kLayerNormEps = 1e-5f;

void apply_activation(Activation a, Matrix& z) {
  switch (a) {
    case Activation::linear: break;
    case Activation::relu: z = z.cwiseMax(0.0f); break;
    case Activation::tanh: z = z.array().tanh().matrix(); break;
  }
}

// delta *= activation'(at the output y of the activation)
void multiply_derivative(Activation a, const Matrix& y, Matrix& delta) {
  switch (a) {
    case Activation::linear: break;
    case Activation::relu: delta = (y.array() > 0.0f).select(delta.array(), 0.0f).matrix(); break;
    case Activation::tanh: delta.array() *= 1.0f - y.array().square(); break;
  }
}

}  // namespace

void MlpSpec::validate() const {
  if (inputs < 1) throw std::invalid_argument("network inputs must be >= 1, got " + std::to_string(inputs));
  if (outputs < 1) throw std::invalid_argument("network outputs must be >= 1, got " + std::to_string(outputs));
  for (int h : hidden)
    if (h < 1 || h > 4096) throw std::invalid_argument("hidden layer sizes must be in [1, 4096], got " + std::to_string(h));
  if (!(final_init > 0.0) || !std::isfinite(final_init))
    throw std::invalid_argument("final_init must be positive and finite");
}

void Mlp::build_layout() {
  layout_.clear();
  Eigen::Index off = 0;
  int in = spec_.inputs;
  const int n = static_cast<int>(spec_.hidden.size()) + 1;
  for (int i = 0; i < n; ++i) {
    Layout L;
    const bool last = i == n - 1;
    L.in = in;
    L.out = last ? spec_.outputs : spec_.hidden[static_cast<std::size_t>(i)];
    L.activation = last ? spec_.output_activation : spec_.hidden_activation;
    L.layer_norm = !last && spec_.layer_norm;
    L.w = off;
    off += static_cast<Eigen::Index>(L.in) * L.out;
    L.b = off;
    off += L.out;
    if (L.layer_norm) {
      L.gain = off;
      off += L.out;
      L.beta = off;
      off += L.out;
    }
    layout_.push_back(L);
    in = L.out;
  }
  theta_.setZero(off);
}

Mlp::Mlp(const MlpSpec& spec, Rng& rng) : spec_(spec) {
  spec_.validate();
  build_layout();
  for (std::size_t i = 0; i < layout_.size(); ++i) {
    const Layout& L = layout_[i];
    const bool last = i + 1 == layout_.size();
    const double a = last ? spec_.final_init : 1.0 / std::sqrt(static_cast<double>(L.in));
    std::uniform_real_distribution<double> u(-a, a);
    for (Eigen::Index k = 0; k < static_cast<Eigen::Index>(L.in) * L.out; ++k) theta_[L.w + k] = static_cast<float>(u(rng));
    if (last)
      for (int k = 0; k < L.out; ++k) theta_[L.b + k] = static_cast<float>(u(rng));
    if (L.layer_norm) theta_.segment(L.gain, L.out).setOnes();
  }
}

const Matrix& Mlp::forward(const Eigen::Ref<const Matrix>& x, MlpWorkspace& ws) const {
  const std::size_t n = layout_.size();
  ws.pre.resize(n);
  ws.normed.resize(n);
  ws.inv_std.resize(n);
  ws.act.resize(n + 1);
  ws.act[0] = x;
  for (std::size_t i = 0; i < n; ++i) {
    const Layout& L = layout_[i];
    Matrix& z = ws.pre[i];
    z.noalias() = W(L) * ws.act[i];
    z.colwise() += segment(L.b, L.out);
    Matrix& y = ws.act[i + 1];
    if (L.layer_norm) {
      // Normalise each sample over the layer's units (Ba et al. 2016); biased variance.
      const Eigen::RowVectorXf mean = z.colwise().mean();
      Matrix& zh = ws.normed[i];
      zh = z.rowwise() - mean;
      ws.inv_std[i] = ((zh.array().square().colwise().sum() / static_cast<float>(L.out)) + kLayerNormEps).rsqrt().matrix();
      zh.array().rowwise() *= ws.inv_std[i].array();
      y = (zh.array().colwise() * segment(L.gain, L.out).array()).matrix();
      y.colwise() += segment(L.beta, L.out);
    } else {
      y = z;
    }
    apply_activation(L.activation, y);
  }
  return ws.act[n];
}

void Mlp::backward(const Eigen::Ref<const Matrix>& dy, MlpWorkspace& ws, Vector* grad, Matrix* dx) const {
  const std::size_t n = layout_.size();
  ws.delta = dy;
  for (std::size_t ii = n; ii-- > 0;) {
    const Layout& L = layout_[ii];
    multiply_derivative(L.activation, ws.act[ii + 1], ws.delta);  // now dL/d(layer-norm output or z)
    if (L.layer_norm) {
      const Matrix& zh = ws.normed[ii];
      if (grad) {
        grad->segment(L.gain, L.out) += (ws.delta.array() * zh.array()).rowwise().sum().matrix();
        grad->segment(L.beta, L.out) += ws.delta.rowwise().sum();
      }
      // dz = inv_std * (g - mean(g) - zh * mean(g .* zh)), with g = delta .* gain, per column.
      Matrix g = (ws.delta.array().colwise() * segment(L.gain, L.out).array()).matrix();
      const float inv_n = 1.0f / static_cast<float>(L.out);
      const Eigen::RowVectorXf mg = g.colwise().sum() * inv_n;
      const Eigen::RowVectorXf mgz = (g.array() * zh.array()).colwise().sum().matrix() * inv_n;
      g = g.rowwise() - mg;
      g -= (zh.array().rowwise() * mgz.array()).matrix();
      g.array().rowwise() *= ws.inv_std[ii].array();
      ws.delta.swap(g);
    }
    if (grad) {
      Eigen::Map<Matrix> gW(grad->data() + L.w, L.out, L.in);
      gW.noalias() += ws.delta * ws.act[ii].transpose();
      grad->segment(L.b, L.out) += ws.delta.rowwise().sum();
    }
    if (ii > 0 || dx) {
      ws.delta_prev.noalias() = W(L).transpose() * ws.delta;
      ws.delta.swap(ws.delta_prev);
    }
  }
  if (dx) *dx = ws.delta;
}

std::vector<DenseLayer> Mlp::to_layers() const {
  std::vector<DenseLayer> out;
  for (const Layout& L : layout_) {
    DenseLayer d;
    d.weights = W(L).cast<double>();
    d.bias = segment(L.b, L.out).cast<double>();
    d.activation = L.activation;
    d.layer_norm = L.layer_norm;
    if (L.layer_norm) {
      d.ln_gain = segment(L.gain, L.out).cast<double>();
      d.ln_bias = segment(L.beta, L.out).cast<double>();
      d.ln_eps = kLayerNormEps;
    }
    out.push_back(std::move(d));
  }
  return out;
}

Mlp Mlp::from_layers(const std::vector<DenseLayer>& layers, double ln_eps_expected) {
  if (layers.empty()) throw std::invalid_argument("policy network has no layers");
  MlpSpec spec;
  spec.inputs = static_cast<int>(layers.front().weights.cols());
  spec.outputs = static_cast<int>(layers.back().weights.rows());
  spec.hidden.clear();
  for (std::size_t i = 0; i + 1 < layers.size(); ++i) {
    const DenseLayer& d = layers[i];
    spec.hidden.push_back(static_cast<int>(d.weights.rows()));
    if (i == 0) {
      spec.hidden_activation = d.activation;
      spec.layer_norm = d.layer_norm;
    } else if (d.activation != spec.hidden_activation || d.layer_norm != spec.layer_norm) {
      throw std::invalid_argument("policy network: hidden layers must share one activation and layer-norm setting");
    }
    if (d.layer_norm && std::abs(d.ln_eps - ln_eps_expected) > 1e-12)
      throw std::invalid_argument("policy network: layer-norm eps must be " + std::to_string(ln_eps_expected));
  }
  if (layers.back().layer_norm) throw std::invalid_argument("policy network: the output layer cannot be layer-normalised");
  spec.output_activation = layers.back().activation;
  spec.validate();
  Mlp m;
  m.spec_ = spec;
  m.build_layout();
  for (std::size_t i = 0; i < layers.size(); ++i) {
    const Layout& L = m.layout_[i];
    const DenseLayer& d = layers[i];
    if (d.weights.rows() != L.out || d.weights.cols() != L.in || d.bias.size() != L.out)
      throw std::invalid_argument("policy network: layer " + std::to_string(i) + " has inconsistent shapes");
    Eigen::Map<Matrix>(m.theta_.data() + L.w, L.out, L.in) = d.weights.cast<float>();
    m.theta_.segment(L.b, L.out) = d.bias.cast<float>();
    if (L.layer_norm) {
      m.theta_.segment(L.gain, L.out) = d.ln_gain.cast<float>();
      m.theta_.segment(L.beta, L.out) = d.ln_bias.cast<float>();
    }
  }
  return m;
}

void Mlp::save(std::ostream& os, std::string_view tag) const {
  SectionWriter s(tag);
  s.pod(static_cast<std::int32_t>(spec_.inputs));
  s.pod(static_cast<std::int32_t>(spec_.outputs));
  s.pod(static_cast<std::int32_t>(spec_.hidden.size()));
  for (int h : spec_.hidden) s.pod(static_cast<std::int32_t>(h));
  s.pod(static_cast<std::int32_t>(spec_.hidden_activation));
  s.pod(static_cast<std::int32_t>(spec_.output_activation));
  s.flag(spec_.layer_norm);
  s.pod(spec_.final_init);
  s.array(theta_);
  s.write_to(os);
}

Mlp Mlp::load(std::istream& is, std::string_view tag) {
  SectionReader s(is, tag);
  Mlp m;
  m.spec_.inputs = s.pod<std::int32_t>();
  m.spec_.outputs = s.pod<std::int32_t>();
  const auto nh = s.pod<std::int32_t>();
  if (nh < 0 || nh > 64) s.corrupt("hidden layer count " + std::to_string(nh));
  m.spec_.hidden.resize(static_cast<std::size_t>(nh));
  for (auto& h : m.spec_.hidden) h = s.pod<std::int32_t>();
  auto act = [&](std::int32_t v) {
    if (v < 0 || v > 2) s.corrupt("activation " + std::to_string(v));
    return static_cast<Activation>(v);
  };
  m.spec_.hidden_activation = act(s.pod<std::int32_t>());
  m.spec_.output_activation = act(s.pod<std::int32_t>());
  m.spec_.layer_norm = s.flag();
  m.spec_.final_init = s.pod<double>();
  try {
    m.spec_.validate();
  } catch (const std::invalid_argument& e) {
    s.corrupt(e.what());
  }
  // The parameters the spec asks for must be in the section before anything is allocated for
  // them: a damaged or foreign spec of valid sizes can ask for gigabytes (found by fuzzing).
  {
    long double count = 0;
    long in = m.spec_.inputs;
    const std::size_t layers = m.spec_.hidden.size() + 1;
    for (std::size_t i = 0; i < layers; ++i) {
      const bool last = i + 1 == layers;
      const long out = last ? m.spec_.outputs : m.spec_.hidden[i];
      count += static_cast<long double>(in) * out + out + (!last && m.spec_.layer_norm ? 2.0L * out : 0.0L);
      in = out;
    }
    if (count * sizeof(Vector::Scalar) > static_cast<long double>(s.remaining()))
      s.corrupt("its network needs " + std::to_string(static_cast<unsigned long long>(count)) +
                " parameters, more than the section holds");
  }
  m.build_layout();
  Vector theta = s.array<Vector>();
  if (theta.size() != m.theta_.size())
    s.corrupt(std::to_string(theta.size()) + " parameters for a network of " + std::to_string(m.theta_.size()));
  s.finish();
  m.theta_ = std::move(theta);
  return m;
}

void soft_update(Mlp& target, const Mlp& source, double tau) {
  const auto t = static_cast<float>(tau);
  target.parameters() = t * source.parameters() + (1.0f - t) * target.parameters();
}

}  // namespace saunter::learn
