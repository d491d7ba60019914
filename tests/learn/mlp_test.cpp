// The network against an independent evaluator (the double-precision policy network of the policy
// file format, with its own exact input gradient) and against finite differences.
#include <gtest/gtest.h>

#include <sstream>

#include "saunter/learn/adam.hpp"
#include "saunter/learn/mlp.hpp"
#include "saunter/util/binary_codec.hpp"

namespace saunter::learn {
namespace {

Mlp make_net(bool layer_norm, Activation hidden, Activation out, int outputs = 1, std::uint64_t seed = 7) {
  MlpSpec s;
  s.inputs = 4;
  s.hidden = {16, 12};
  s.outputs = outputs;
  s.hidden_activation = hidden;
  s.output_activation = out;
  s.layer_norm = layer_norm;
  s.final_init = 0.5;  // not tiny, so the output layer matters in the checks
  Rng rng(seed);
  Mlp m(s, rng);
  // Non-trivial layer-norm gains and biases so their gradients are exercised.
  std::normal_distribution<float> n(0.0f, 0.3f);
  for (Eigen::Index i = 0; i < m.parameter_count(); ++i) m.parameters()[i] += n(rng) * 0.2f;
  return m;
}

PolicyNetwork as_policy(const Mlp& m) {
  PolicyNetwork p;
  p.model = "test";
  p.inputs = {"a", "b", "c", "slope"};
  p.input_offset = Eigen::VectorXd::Zero(4);
  p.input_scale = Eigen::VectorXd::Ones(4);
  p.layers = m.to_layers();
  p.output_scale = 1.0;
  p.u_max = 100.0;
  p.validate();
  return p;
}

class MlpForms : public ::testing::TestWithParam<std::tuple<bool, Activation>> {};

TEST_P(MlpForms, ForwardAndInputGradientMatchTheDoublePrecisionPolicy) {
  const auto [ln, act] = GetParam();
  const Mlp m = make_net(ln, act, Activation::tanh);
  const PolicyNetwork p = as_policy(m);
  Rng rng(3);
  std::normal_distribution<float> n;
  Matrix x(4, 9);
  for (Eigen::Index i = 0; i < x.size(); ++i) x(i) = n(rng);
  MlpWorkspace ws;
  const Matrix y = m.forward(x, ws);
  Matrix dx;
  m.backward(Matrix::Ones(1, 9), ws, nullptr, &dx);
  for (int j = 0; j < 9; ++j) {
    Eigen::VectorXd g;
    const double u = p.evaluate(x.col(j).cast<double>(), &g);
    EXPECT_NEAR(y(0, j), u, 2e-6);
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(dx(i, j), g[i], 1e-5 * (1.0 + std::abs(g[i]))) << "sample " << j;
  }
}

// Smooth activations only: a ReLU kink inside the difference step would break the reference (ReLU's
// derivative is checked exactly against the policy's input gradient above).
class MlpSmoothForms : public ::testing::TestWithParam<std::tuple<bool, Activation>> {};

TEST_P(MlpSmoothForms, ParameterGradientMatchesCentralDifferences) {
  const auto [ln, act] = GetParam();
  Mlp m = make_net(ln, act, Activation::linear, 2);
  Rng rng(11);
  std::normal_distribution<float> n;
  Matrix x(4, 6), c(2, 6);
  for (Eigen::Index i = 0; i < x.size(); ++i) x(i) = n(rng);
  for (Eigen::Index i = 0; i < c.size(); ++i) c(i) = n(rng);
  MlpWorkspace ws;
  // L = sum(c .* y): dL/dy = c.
  auto loss = [&](const Mlp& net) {
    MlpWorkspace w;
    return (net.forward(x, w).cast<double>().array() * c.cast<double>().array()).sum();
  };
  m.forward(x, ws);
  Vector grad = Vector::Zero(m.parameter_count());
  m.backward(c, ws, &grad, nullptr);
  const float h = 1e-2f;
  double worst = 0.0;
  for (Eigen::Index i = 0; i < m.parameter_count(); ++i) {
    Mlp a = m, b = m;
    a.parameters()[i] += h;
    b.parameters()[i] -= h;
    const double fd = (loss(a) - loss(b)) / (2.0 * h);
    worst = std::max(worst, std::abs(fd - grad[i]) / (1.0 + std::abs(fd)));
  }
  // Float rounding (~1e-7 / h) and O(h^2) truncation; a wrong term would be O(1).
  EXPECT_LT(worst, 5e-3);
}

INSTANTIATE_TEST_SUITE_P(Kinds, MlpSmoothForms,
                         ::testing::Values(std::make_tuple(false, Activation::tanh),
                                           std::make_tuple(true, Activation::tanh)));
INSTANTIATE_TEST_SUITE_P(Kinds, MlpForms,
                         ::testing::Values(std::make_tuple(false, Activation::tanh),
                                           std::make_tuple(true, Activation::tanh),
                                           std::make_tuple(false, Activation::relu),
                                           std::make_tuple(true, Activation::relu)));

TEST(Mlp, InitialisationIsSeededAndBounded) {
  MlpSpec s;
  s.inputs = 5;
  Rng a(1), b(1), c(2);
  const Mlp m1(s, a), m2(s, b), m3(s, c);
  EXPECT_EQ(m1.parameters(), m2.parameters());
  EXPECT_NE(m1.parameters(), m3.parameters());
  EXPECT_EQ(m1.parameter_count(), 5 * 64 + 64 + 64 * 64 + 64 + 64 + 1);
  // The last layer starts small (Lillicrap et al.), so initial actions are near zero.
  const auto last = m1.to_layers().back();
  EXPECT_LE(last.weights.cwiseAbs().maxCoeff(), 3e-3);
}

TEST(Mlp, LayerRoundTripAndBinaryRoundTrip) {
  const Mlp m = make_net(true, Activation::relu, Activation::tanh);
  const Mlp back = Mlp::from_layers(m.to_layers());
  EXPECT_EQ(back.parameters(), m.parameters());
  std::stringstream ss;
  m.save(ss, "TEST");
  const Mlp loaded = Mlp::load(ss, "TEST");
  EXPECT_EQ(loaded.parameters(), m.parameters());
  EXPECT_EQ(loaded.spec().hidden, m.spec().hidden);
  std::stringstream bad(ss.str().substr(0, 20));
  EXPECT_THROW(Mlp::load(bad, "TEST"), std::invalid_argument);
  std::stringstream other(ss.str());
  EXPECT_THROW(Mlp::load(other, "ACTR"), std::invalid_argument);  // another section
}

// Found by fuzzing (fuzz_checkpoint): a well-formed section whose spec asks for a huge network of
// valid layer sizes must be refused before the parameters are allocated, not end in bad_alloc.
TEST(Mlp, ASectionWhoseSpecNeedsMoreParametersThanItHoldsIsRefusedBeforeAllocating) {
  SectionWriter w("TEST");
  w.pod(std::int32_t{4});   // inputs
  w.pod(std::int32_t{1});   // outputs
  w.pod(std::int32_t{64});  // hidden layers
  for (int i = 0; i < 64; ++i) w.pod(std::int32_t{4096});
  w.pod(std::int32_t{0});  // relu
  w.pod(std::int32_t{0});
  w.flag(false);
  w.pod(3e-3);
  w.array(Eigen::VectorXf::Zero(3));
  std::stringstream ss;
  w.write_to(ss);
  try {
    Mlp::load(ss, "TEST");
    ADD_FAILURE() << "a network of a billion parameters was read from 12 bytes";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("more than the section holds"), std::string::npos) << e.what();
  }
}

TEST(Mlp, RejectsLayersItCannotRepresent) {
  auto layers = make_net(false, Activation::relu, Activation::tanh).to_layers();
  layers[1].activation = Activation::tanh;  // mixed hidden activations
  EXPECT_THROW(Mlp::from_layers(layers), std::invalid_argument);
  layers = make_net(false, Activation::relu, Activation::tanh).to_layers();
  layers[1].weights.resize(3, 3);
  EXPECT_THROW(Mlp::from_layers(layers), std::invalid_argument);
  MlpSpec s;
  s.hidden = {0};
  EXPECT_THROW(s.validate(), std::invalid_argument);
}

TEST(Adam, FirstStepHasTheLearningRateAndMinimisesAQuadratic) {
  AdamOptions o;
  o.learning_rate = 0.01;
  Adam adam(3, o);
  Eigen::VectorXf p(3);
  p << 1.0f, -2.0f, 0.5f;
  const Eigen::VectorXf target = Eigen::VectorXf::Constant(3, 0.25f);
  Eigen::VectorXf g = 2.0f * (p - target);
  const Eigen::VectorXf before = p;
  adam.step(p, g);
  // Bias correction makes the first step lr * sign(g) in each coordinate.
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(std::abs(p[i] - before[i]), 0.01, 1e-6);
  for (int k = 0; k < 3000; ++k) {
    g = 2.0f * (p - target);
    adam.step(p, g);
  }
  EXPECT_LT((p - target).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(Adam, ClipsTheGlobalNormAndRoundTrips) {
  AdamOptions o;
  o.learning_rate = 0.1;
  o.clip_norm = 1.0;
  o.beta1 = 0.0;  // plain RMS-scaled step, so clipping shows in m
  Adam a(2, o), b(2, o);
  Eigen::VectorXf p1 = Eigen::VectorXf::Zero(2), p2 = p1;
  Eigen::VectorXf g(2);
  g << 300.0f, 400.0f;
  EXPECT_DOUBLE_EQ(a.step(p1, g), 500.0);
  b.step(p2, g / 500.0f);  // the clipped gradient itself
  EXPECT_TRUE(p1.isApprox(p2, 1e-6f));
  std::stringstream ss;
  a.save(ss, "AOPT");
  Adam c = Adam::load(ss, "AOPT");
  Eigen::VectorXf p3 = p1;
  a.step(p1, g);
  c.step(p3, g);
  EXPECT_EQ(p1, p3);
  AdamOptions bad;
  bad.beta2 = 1.0;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace saunter::learn
