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
  std::string summary;  ///< a few words for the option's help ("starts perturbed by 40%")
  double threshold;     ///< the success rate learning-study counts as learned on this task
  void (*apply)(TrainingSpec&);  ///< sets the task's options (the rest of the spec is left as it is)
};

/// Every task, "easy" (the defaults) first.
const std::vector<TrainingTask>& training_tasks();
/// The task called `name`, or null.
const TrainingTask* find_training_task(const std::string& name);
/// The task names, for the option's choices.
std::vector<std::string> training_task_names();
/// The `task` option's help, made from the tasks' summaries (and with `thresholds`, each one's
/// learning-study threshold).
std::string training_task_help(bool thresholds);
/// The `task` option's setter: `s` from the task called `name` (an unknown name is left for the
/// option's check to refuse, naming the choices), and s.task = name. Returns the task, or null.
const TrainingTask* set_training_task(TrainingSpec& s, std::string name);

}  // namespace saunter::app
