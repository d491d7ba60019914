#pragma once
/// The named tasks of `train` and `learning-study` (--task easy|hard|rough): each is a starting
/// set of the walking MDP's options (the starts, the ground, the evaluation set) and of the success
/// rate that counts as learned. The task is applied before every other option, so a flag given
/// beside it changes that one value of the task (--task rough --terrain normal:sd=0.03).
#include <string>
#include <vector>

namespace saunter::app {

struct TrainingSpec;

struct TrainingTask {
  std::string name;     ///< easy | hard | rough
  std::string summary;  ///< one line for --help and docs
  double threshold;     ///< the success rate learning-study counts as learned on this task
  void (*apply)(TrainingSpec&);  ///< sets the task's options (the rest of the spec is left as it is)
};

/// Every task, "easy" (the defaults) first.
const std::vector<TrainingTask>& training_tasks();
/// The task called `name`, or null.
const TrainingTask* find_training_task(const std::string& name);
/// The task names, for the option's choices.
std::vector<std::string> training_task_names();

}  // namespace saunter::app
