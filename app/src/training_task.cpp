#include "saunter/app/training_task.hpp"

#include "saunter/app/training_spec.hpp"
#include "saunter/util/format.hpp"

namespace saunter::app {

namespace {

// The task's part of a spec back at the defaults: the walking MDP, its ground and both sets.
void easy(TrainingSpec& s) {
  const TrainingSpec d;
  s.env = d.env;
  s.terrain = d.terrain;
  s.eval = d.eval;
  s.validation_seed = d.validation_seed;
}

// Starts perturbed by up to 40% per coordinate, in training and evaluation: the set on which the
// best fixed energy-shaping laws reach 80-86% (docs/learning.md) and the study's flat task.
void hard(TrainingSpec& s) {
  easy(s);
  s.env.perturbation = 0.4;
  s.eval.perturbation = 0.4;
}

// Every step on its own slope, normal about the episode's (each case's) slope over the whole
// training range; success is walking the 100 steps of a case on the seeded evaluation ground. The
// spread is where the trained policies of docs/learning.md ("A task that separates") stop
// walking every case.
void rough(TrainingSpec& s) {
  easy(s);
  s.terrain.terrain = "normal:sd=0.05";
}

}  // namespace

const std::vector<TrainingTask>& training_tasks() {
  static const std::vector<TrainingTask> tasks = {
      {"easy", "the defaults", 0.95, &easy},
      {"hard", "starts perturbed by 40%", 0.85, &hard},
      {"rough", "each step's slope normal with sd 0.05 rad", 0.8, &rough},
  };
  return tasks;
}

const TrainingTask* find_training_task(const std::string& name) {
  for (const auto& t : training_tasks())
    if (t.name == name) return &t;
  return nullptr;
}

std::vector<std::string> training_task_names() {
  std::vector<std::string> n;
  for (const auto& t : training_tasks()) n.push_back(t.name);
  return n;
}

std::string training_task_help(bool thresholds) {
  std::string h = thresholds ? "named task the options below start from, with its {threshold} ("
                             : "named task the options below start from (";
  for (const auto& t : training_tasks()) {
    h += t.name + ": " + t.summary;
    if (thresholds) h += ", " + format_g(t.threshold);
    h += "; ";
  }
  return h + "docs/learning.md, \"Tasks\")";
}

const TrainingTask* set_training_task(TrainingSpec& s, std::string name) {
  const TrainingTask* t = find_training_task(name);
  if (t) t->apply(s);
  s.task = std::move(name);
  return t;
}

}  // namespace saunter::app
