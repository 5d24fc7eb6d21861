// Registration of the MuJoCo envs: the three cheetah tasks and the three Fetch tasks.
#include <memory>

#include "fetch.h"
#include "half_cheetah.h"
#include "xplore/plugin.h"

XPLORE_PLUGIN("mujoco", "1.0.0", registry) {
  using namespace xplore;
  using namespace xplore::mujoco;

  const struct {
    CheetahTask task;
    const char* summary;
  } cheetahs[] = {
      {CheetahTask::run, "Planar cheetah: run forward (Gym HalfCheetah-v2 figures)"},
      {CheetahTask::sparse, "Planar cheetah: reward 1 per step while the torso is beyond x = 5 (VIME)"},
      {CheetahTask::local_max_escape, "Planar cheetah: 0 near the origin, -1 outside |x| <= 1, 100 from x = 5 (QXplore)"},
  };
  for (const auto& c : cheetahs) {
    const CheetahTask task = c.task;
    registry.add_env(HalfCheetah::id(task), c.summary, HalfCheetah::schema(task),
                     [task](const Params& p, const EnvContext&) -> std::unique_ptr<Env> {
                       return std::make_unique<HalfCheetah>(HalfCheetah::config_from(task, p));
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
