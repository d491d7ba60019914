#include "saunter/control/policy_network.hpp"

#include <cmath>
#include <fstream>
#include <stdexcept>

#include "saunter/util/atomic_file.hpp"
#include "saunter/util/json_file.hpp"

namespace saunter {

std::string to_string(Activation a) {
  switch (a) {
    case Activation::linear: return "linear";
    case Activation::relu: return "relu";
    case Activation::tanh: return "tanh";
  }
  return "linear";
}

namespace {

Activation parse_activation(const std::string& s, const std::string& where) {
  if (s == "linear") return Activation::linear;
  if (s == "relu") return Activation::relu;
  if (s == "tanh") return Activation::tanh;
  throw std::invalid_argument(where + ": activation '" + s + "': allowed are linear, relu, tanh");
}

Eigen::VectorXd read_vector(const nlohmann::json& j, const std::string& key, const std::string& where) {
  if (!j.contains(key) || !j[key].is_array()) throw std::invalid_argument(where + ": missing array '" + key + "'");
  Eigen::VectorXd v(static_cast<Eigen::Index>(j[key].size()));
  for (std::size_t i = 0; i < j[key].size(); ++i) {
    const auto& e = j[key][i];
    if (!e.is_number()) throw std::invalid_argument(where + ": '" + key + "' must hold numbers only");
    v[static_cast<Eigen::Index>(i)] = e.get<double>();
  }
  return v;
}

std::vector<double> as_std(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

Eigen::VectorXd activate(Activation a, const Eigen::VectorXd& z) {
  switch (a) {
    case Activation::relu: return z.cwiseMax(0.0);
    case Activation::tanh: return z.array().tanh();
    case Activation::linear: break;
  }
  return z;
}

Eigen::VectorXd activation_derivative(Activation a, const Eigen::VectorXd& z) {
  switch (a) {
    case Activation::relu: return (z.array() > 0.0).cast<double>();
    case Activation::tanh: return 1.0 - z.array().tanh().square();
    case Activation::linear: break;
  }
  return Eigen::VectorXd::Ones(z.size());
}

}  // namespace

void PolicyNetwork::validate() const {
  const auto n_in = static_cast<Eigen::Index>(inputs.size());
  if (n_in == 0) throw std::invalid_argument("policy: 'inputs' is empty");
  if (input_offset.size() != n_in || input_scale.size() != n_in)
    throw std::invalid_argument("policy: input_offset and input_scale must have one entry per input (" + std::to_string(n_in) + ")");
  if (!input_offset.allFinite() || !input_scale.allFinite() || (input_scale.array() == 0.0).any())
    throw std::invalid_argument("policy: input_offset/input_scale must be finite, scales non-zero");
  if (layers.empty()) throw std::invalid_argument("policy: no layers");
  Eigen::Index width = n_in;
  for (std::size_t i = 0; i < layers.size(); ++i) {
    const DenseLayer& L = layers[i];
    const std::string at = "policy: layer " + std::to_string(i);
    if (L.weights.cols() != width)
      throw std::invalid_argument(at + ": weights have " + std::to_string(L.weights.cols()) + " columns, expected " + std::to_string(width));
    if (L.weights.rows() == 0 || L.bias.size() != L.weights.rows())
      throw std::invalid_argument(at + ": bias must have one entry per output (" + std::to_string(L.weights.rows()) + ")");
    if (!L.weights.allFinite() || !L.bias.allFinite()) throw std::invalid_argument(at + ": non-finite weights or bias");
    if (L.layer_norm && (L.ln_gain.size() != L.weights.rows() || L.ln_bias.size() != L.weights.rows() ||
                         !L.ln_gain.allFinite() || !L.ln_bias.allFinite() || !(L.ln_eps > 0)))
      throw std::invalid_argument(at + ": layer_norm gain/bias must match the outputs and be finite, eps > 0");
    width = L.weights.rows();
  }
  if (width != 1) throw std::invalid_argument("policy: the last layer must have 1 output, has " + std::to_string(width));
  if (!(std::isfinite(output_scale) && output_scale > 0)) throw std::invalid_argument("policy: output_scale must be finite and > 0");
  if (!(std::isfinite(u_max) && u_max > 0)) throw std::invalid_argument("policy: u_max must be finite and > 0");
}

nlohmann::json PolicyNetwork::to_json() const {
  nlohmann::json j;
  j["format"] = "saunter-policy";
  j["version"] = kFormatVersion;
  j["model"] = model;
  j["inputs"] = inputs;
  j["input_offset"] = as_std(input_offset);
  j["input_scale"] = as_std(input_scale);
  j["layers"] = nlohmann::json::array();
  for (const DenseLayer& L : layers) {
    nlohmann::json l;
    l["in"] = L.weights.cols();
    l["out"] = L.weights.rows();
    l["activation"] = to_string(L.activation);
    nlohmann::json rows = nlohmann::json::array();
    for (Eigen::Index r = 0; r < L.weights.rows(); ++r) rows.push_back(as_std(L.weights.row(r).transpose()));
    l["weights"] = rows;
    l["bias"] = as_std(L.bias);
    if (L.layer_norm) l["layer_norm"] = {{"gain", as_std(L.ln_gain)}, {"bias", as_std(L.ln_bias)}, {"eps", L.ln_eps}};
    j["layers"].push_back(l);
  }
  j["output_scale"] = output_scale;
  j["u_max"] = u_max;
  j["training"] = training;
  return j;
}

namespace {
PolicyNetwork parse_policy(const nlohmann::json& j, const std::string& where);
}  // namespace

PolicyNetwork PolicyNetwork::from_json(const nlohmann::json& j, const std::string& where) {
  return with_json_fields(where, [&] { return parse_policy(j, where); });
}

namespace {

PolicyNetwork parse_policy(const nlohmann::json& j, const std::string& where) {
  constexpr int kFormatVersion = PolicyNetwork::kFormatVersion;
  if (!j.is_object()) throw std::invalid_argument(where + ": not a JSON object");
  if (j.value("format", "") != "saunter-policy") throw std::invalid_argument(where + ": \"format\" must be \"saunter-policy\"");
  if (j.value("version", -1) != kFormatVersion)
    throw std::invalid_argument(where + ": unsupported version (this build reads version " + std::to_string(kFormatVersion) + ")");
  PolicyNetwork p;
  try {
    p.model = j.at("model").get<std::string>();
    p.inputs = j.at("inputs").get<std::vector<std::string>>();
    p.input_offset = read_vector(j, "input_offset", where);
    p.input_scale = read_vector(j, "input_scale", where);
    if (!j.contains("layers") || !j["layers"].is_array()) throw std::invalid_argument(where + ": missing array 'layers'");
    for (std::size_t i = 0; i < j["layers"].size(); ++i) {
      const auto& l = j["layers"][i];
      const std::string at = where + ": layer " + std::to_string(i);
      DenseLayer L;
      L.activation = parse_activation(l.at("activation").get<std::string>(), at);
      const auto& rows = l.at("weights");
      if (!rows.is_array() || rows.empty() || !rows[0].is_array()) throw std::invalid_argument(at + ": weights must be a non-empty array of rows");
      const std::size_t cols = rows[0].size();
      L.weights.resize(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(cols));
      for (std::size_t r = 0; r < rows.size(); ++r) {
        if (!rows[r].is_array() || rows[r].size() != cols) throw std::invalid_argument(at + ": weight rows differ in length");
        for (std::size_t c = 0; c < cols; ++c) {
          if (!rows[r][c].is_number()) throw std::invalid_argument(at + ": weights must be numbers (NaN is not allowed)");
          L.weights(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = rows[r][c].get<double>();
        }
      }
      L.bias = read_vector(l, "bias", at);
      if (l.contains("layer_norm")) {
        L.layer_norm = true;
        L.ln_gain = read_vector(l["layer_norm"], "gain", at + " layer_norm");
        L.ln_bias = read_vector(l["layer_norm"], "bias", at + " layer_norm");
        L.ln_eps = l["layer_norm"].value("eps", 1e-5);
      }
      if (l.contains("in") && l["in"].get<long>() != L.weights.cols()) throw std::invalid_argument(at + ": 'in' does not match the weights");
      if (l.contains("out") && l["out"].get<long>() != L.weights.rows()) throw std::invalid_argument(at + ": 'out' does not match the weights");
      p.layers.push_back(std::move(L));
    }
    p.output_scale = j.at("output_scale").get<double>();
    p.u_max = j.at("u_max").get<double>();
    if (j.contains("training")) p.training = j["training"];
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(where + ": missing or mistyped field (" + std::string(e.what()) + ")");
  }
  try {
    p.validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(where + ": " + e.what());
  }
  return p;
}

}  // namespace

PolicyNetwork PolicyNetwork::load(const std::filesystem::path& file) {
  const std::string where = "policy file " + file.string();
  const nlohmann::json j = read_json_file(file, where);
  return from_json(j, where);
}

void PolicyNetwork::save(const std::filesystem::path& file) const {
  validate();
  write_file_atomically(file, to_json().dump(1) + "\n");
}

double PolicyNetwork::evaluate(const Eigen::VectorXd& x, Eigen::VectorXd* gradient) const {
  if (x.size() != input_offset.size())
    throw std::invalid_argument("policy: got " + std::to_string(x.size()) + " inputs, expects " + std::to_string(input_offset.size()));
  // Forward pass, keeping what the backward pass needs.
  std::vector<Eigen::VectorXd> pre(layers.size()), normed(layers.size());
  std::vector<double> sigma(layers.size(), 1.0);
  Eigen::VectorXd a = (x - input_offset).cwiseProduct(input_scale);
  for (std::size_t i = 0; i < layers.size(); ++i) {
    const DenseLayer& L = layers[i];
    Eigen::VectorXd z = L.weights * a + L.bias;
    if (L.layer_norm) {
      const double mu = z.mean();
      const double var = (z.array() - mu).square().mean();
      sigma[i] = std::sqrt(var + L.ln_eps);
      normed[i] = (z.array() - mu) / sigma[i];
      z = L.ln_gain.cwiseProduct(normed[i]) + L.ln_bias;
    }
    pre[i] = z;
    a = activate(L.activation, z);
  }
  const double u = output_scale * a[0];
  if (gradient) {
    // Backward pass for the scalar output.
    Eigen::VectorXd g = Eigen::VectorXd::Constant(1, output_scale);
    for (std::size_t k = layers.size(); k-- > 0;) {
      const DenseLayer& L = layers[k];
      g = g.cwiseProduct(activation_derivative(L.activation, pre[k]));
      if (L.layer_norm) {
        const Eigen::VectorXd dh = g.cwiseProduct(L.ln_gain);
        const double n = static_cast<double>(dh.size());
        const double m1 = dh.sum() / n, m2 = dh.dot(normed[k]) / n;
        g = (dh.array() - m1 - normed[k].array() * m2) / sigma[k];
      }
      g = L.weights.transpose() * g;
    }
    *gradient = g.cwiseProduct(input_scale);
  }
  return u;
}

}  // namespace saunter
