// SPDX-License-Identifier: MIT
// Registration of the MuJoCo envs: the cheetah tasks (the sparse ones in Gym's timing and
// in VIME's) and the three Fetch tasks.
#include <memory>

#include "fetch.h"
#include "half_cheetah.h"
#include "xplore/plugin.h"

XPLORE_PLUGIN("mujoco", "1.0.0", registry) {
  using namespace xplore;
  using namespace xplore::mujoco;

  const struct {
    CheetahTask task;
    CheetahTiming timing;
    const char* summary;
  } cheetahs[] = {
      {CheetahTask::run, CheetahTiming::gym, "Planar cheetah: run forward (Gym HalfCheetah-v2 figures)"},
      {CheetahTask::sparse, CheetahTiming::vime,
       "Planar cheetah, VIME's task: 1 per step while the centre of mass is beyond x = 5, frame skip 1"},
      {CheetahTask::local_max_escape, CheetahTiming::vime,
       "Planar cheetah, the paper's: centre of mass 0 at |x| <= 1, -1 outside, 100 from x = 5, frame skip 1"},
      {CheetahTask::sparse, CheetahTiming::gym,
       "Planar cheetah: 1 per step while the torso is beyond x = 5, Gym's frame skip 5 (an easier variant)"},
      {CheetahTask::local_max_escape, CheetahTiming::gym,
       "Planar cheetah: torso 0 at |x| <= 1, -1 outside, 100 from x = 5, Gym's frame skip 5 (an easier variant)"},
  };
  for (const auto& c : cheetahs) {
    const CheetahTask task = c.task;
    const CheetahTiming timing = c.timing;
    registry.add_env(HalfCheetah::id(task, timing), c.summary, HalfCheetah::schema(task),
                     [task, timing](const Params& p, const EnvContext&) -> std::unique_ptr<Env> {
                       HalfCheetah::Config config = HalfCheetah::config_from(task, p);
                       config.timing = timing;
                       return std::make_unique<HalfCheetah>(std::move(config));
                     });
  }

  const struct {
    FetchTask task;
    const char* summary;
  } fetches[] = {
      {FetchTask::push, "Goal task: push a block to a goal on the table (Gym FetchPush-v1 figures)"},
      {FetchTask::slide, "Goal task: slide a puck to a goal on a long, slippery table (Gym FetchSlide-v1 figures)"},
      {FetchTask::pick_and_place, "Goal task: grasp a block and carry it to a goal, often in the air (Gym FetchPickAndPlace-v1)"},
  };
  for (const auto& f : fetches) {
    const FetchTask task = f.task;
    registry.add_env(Fetch::figures(task).id, f.summary, Fetch::schema(task),
                     [task](const Params& p, const EnvContext&) -> std::unique_ptr<Env> {
                       return std::make_unique<Fetch>(Fetch::config_from(task, p));
                     });
  }
}
