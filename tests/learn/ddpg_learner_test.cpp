// DDPG on a tiny 1-D control task with a known answer, and the learner's bookkeeping.
#include <gtest/gtest.h>

#include <sstream>

#include "saunter/learn/ddpg_learner.hpp"
#include "saunter/learn/exploration_noise.hpp"

namespace saunter::learn {
namespace {

// x' = clamp(x + 0.5 a, -2, 2), r = -x'^2, episodes of 10 steps from x0 ~ U(-1, 1). The optimal
// policy drives x to 0 as fast as |a| <= 1 allows: a = -clamp(2x, -1, 1).
struct PointTask {
  double x = 0.0;
  double step(double a) {
    x = std::clamp(x + 0.5 * a, -2.0, 2.0);
    return -x * x;
  }
};

DdpgOptions small_options() {
  DdpgOptions o;
  o.actor_hidden = {32, 32};
  o.critic_hidden = {32, 32};
  o.actor_adam.learning_rate = 1e-3;
  o.critic_adam.learning_rate = 2e-3;
  o.tau = 0.01;
  return o;
}

TEST(Ddpg, LearnsToDriveAPointToTheOrigin) {
  Rng rng(42);
  DdpgLearner learner(1, 1, small_options(), rng);
  ReplayOptions ro;
  ro.capacity = 20000;
  ReplayBuffer replay(1, 1, ro);
  NoiseOptions no;
  no.kind = NoiseKind::gaussian;
  no.sigma = 0.3;
  ActionNoise noise(no);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  ReplayBatch batch;
  Eigen::RowVectorXd td;
  MlpWorkspace ws;
  PointTask task;
  const double gamma = 0.9;
  for (int episode = 0; episode < 400; ++episode) {
    task.x = u(rng);
    for (int k = 0; k < 10; ++k) {
      Matrix obs(1, 1);
      obs(0, 0) = static_cast<float>(task.x);
      const double a = std::clamp(static_cast<double>(learner.actor().forward(obs, ws)(0, 0)) + noise.sample(rng), -1.0, 1.0);
      const double r = task.step(a);
      Matrix next(1, 1), act(1, 1);
      next(0, 0) = static_cast<float>(task.x);
      act(0, 0) = static_cast<float>(a);
      Eigen::RowVectorXf rew(1), disc(1);
      rew[0] = static_cast<float>(r);
      disc[0] = static_cast<float>(gamma);  // truncation is not a terminal: bootstrap
      replay.insert(obs, act, rew, next, disc);
      if (replay.size() >= 256) {
        replay.sample(64, 0.4 + 0.6 * episode / 400.0, rng, batch);
        learner.update(batch, &td);
        replay.update_priorities(batch.ids, td);
      }
    }
  }
  EXPECT_EQ(learner.updates(), 4000 - 255);
  // The greedy policy pushes towards the origin, saturating far from it ...
  for (double x : {-1.5, -0.8, -0.4, 0.4, 0.8, 1.5}) {
    Matrix obs(1, 1);
    obs(0, 0) = static_cast<float>(x);
    const double a = learner.actor().forward(obs, ws)(0, 0);
    EXPECT_LT(a * x, 0.0) << "x = " << x << ", a = " << a;
    if (std::abs(x) >= 0.8) {
      EXPECT_GT(std::abs(a), 0.8) << "x = " << x;
    }
  }
  // ... and the closed loop settles near it within a few steps.
  for (double x0 : {-0.9, 0.9}) {
    task.x = x0;
    for (int k = 0; k < 6; ++k) {
      Matrix obs(1, 1);
      obs(0, 0) = static_cast<float>(task.x);
      task.step(learner.actor().forward(obs, ws)(0, 0));
    }
    EXPECT_LT(std::abs(task.x), 0.15) << "from " << x0;
  }
}

TEST(Ddpg, TdErrorsOfTheUpdateMatchTheSnapshotFunction) {
  Rng rng(5);
  DdpgLearner learner(3, 1, small_options(), rng);
  ReplayBatch b;
  b.obs = Matrix::Random(3, 16);
  b.next_obs = Matrix::Random(3, 16);
  b.action = Matrix::Random(1, 16);
  b.reward = Eigen::RowVectorXf::Random(16);
  b.discount = Eigen::RowVectorXf::Constant(16, 0.99f);
  b.discount[3] = 0.0f;
  b.weight = Eigen::RowVectorXf::Ones(16);
  MlpWorkspace ws;
  const Eigen::RowVectorXd expected = td_errors(learner.networks(), b.obs, b.action, b.reward, b.next_obs, b.discount, ws);
  Eigen::RowVectorXd got;
  learner.update(b, &got);
  ASSERT_EQ(got.size(), 16);
  for (int i = 0; i < 16; ++i) EXPECT_NEAR(got[i], expected[i], 1e-5);
  // Soft targets moved by tau only.
  const Vector d = learner.networks().target_actor.parameters() - learner.actor().parameters();
  EXPECT_GT(d.norm(), 0.0f);
}

TEST(Ddpg, HardTargetUpdatesCopyEveryKAndStateRoundTrips) {
  DdpgOptions o = small_options();
  o.hard_update_every = 3;
  Rng rng(9);
  DdpgLearner learner(2, 1, o, rng);
  ReplayBatch b;
  b.obs = Matrix::Random(2, 8);
  b.next_obs = Matrix::Random(2, 8);
  b.action = Matrix::Random(1, 8);
  b.reward = Eigen::RowVectorXf::Random(8);
  b.discount = Eigen::RowVectorXf::Constant(8, 0.9f);
  b.weight = Eigen::RowVectorXf::Ones(8);
  const Vector t0 = learner.networks().target_critic.parameters();
  learner.update(b);
  learner.update(b);
  EXPECT_EQ(learner.networks().target_critic.parameters(), t0);
  learner.update(b);
  EXPECT_EQ(learner.networks().target_critic.parameters(), learner.critic().parameters());

  std::stringstream ss;
  learner.save(ss);
  DdpgLearner copy = DdpgLearner::load(ss, o);
  learner.update(b);
  copy.update(b);
  EXPECT_EQ(copy.actor().parameters(), learner.actor().parameters());
  EXPECT_EQ(copy.critic().parameters(), learner.critic().parameters());
  std::stringstream truncated(ss.str().substr(0, 100));
  EXPECT_THROW(DdpgLearner::load(truncated, o), std::invalid_argument);
}

TEST(ParameterNoise, AdaptationHoldsTheActionDistanceNearItsTarget) {
  MlpSpec s;
  s.inputs = 4;
  s.hidden = {32, 32};
  s.output_activation = Activation::tanh;
  s.layer_norm = true;
  s.final_init = 0.3;
  Rng rng(17);
  const Mlp actor(s, rng);
  NoiseOptions no;
  no.kind = NoiseKind::parameter;
  no.param_target = 0.2;
  no.param_initial = 0.001;
  ParameterNoise pn(no);
  Matrix obs = Matrix::Random(4, 200);
  MlpWorkspace ws;
  Mlp perturbed;
  std::vector<double> late;
  for (int k = 0; k < 1500; ++k) {
    pn.perturb(actor, perturbed, rng);
    const double d = action_distance(actor, perturbed, obs, ws);
    pn.adapt(d);
    if (k >= 1000) late.push_back(d);
  }
  double mean = 0.0;
  for (double d : late) mean += d;
  mean /= static_cast<double>(late.size());
  // It started 100x too small; the adaptive scale brought the measured distance to the target.
  EXPECT_NEAR(mean, 0.2, 0.04);
  EXPECT_GT(pn.sigma(), 0.01);
}

TEST(ExplorationNoise, OrnsteinUhlenbeckIsMeanRevertingWithTheStationaryVariance) {
  NoiseOptions no;
  no.kind = NoiseKind::ou;
  no.sigma = 0.2;
  no.ou_theta = 0.15;
  ActionNoise n(no);
  Rng rng(3);
  double sum = 0.0, sq = 0.0, lag = 0.0, prev = 0.0;
  const int N = 200000;
  for (int i = 0; i < N; ++i) {
    const double x = n.sample(rng);
    sum += x;
    sq += x * x;
    lag += x * prev;
    prev = x;
  }
  EXPECT_NEAR(lag / sq, 0.85, 0.02);
  // x_{k+1} = (1 - theta) x_k + c e_k with c = sigma sqrt(theta (2 - theta)): stationary variance sigma^2.
  const double var = 0.04;
  // and lag-one autocorrelation 1 - theta (Gaussian noise has none).
  EXPECT_NEAR(sum / N, 0.0, 0.02);
  EXPECT_NEAR(sq / N, var, 0.1 * var);
  EXPECT_THROW(parse_noise_kind("pink"), std::invalid_argument);
}

}  // namespace
}  // namespace saunter::learn
