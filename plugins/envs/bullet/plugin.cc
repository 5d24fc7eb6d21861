// SPDX-License-Identifier: MIT
// Registration of the Bullet cheetah tasks.
#include <memory>

#include "cheetah.h"
#include "xplore/plugin.h"

XPLORE_PLUGIN("bullet", "1.0.0", registry) {
  using namespace xplore;
  using namespace xplore::bullet;

  const struct {
    CheetahTask task;
    const char* summary;
  } cheetahs[] = {
      {CheetahTask::run, "Planar cheetah on Bullet: run forward (Gym HalfCheetah-v2 figures; mujoco/HalfCheetah-v2's twin)"},
      {CheetahTask::sparse, "Planar cheetah on Bullet: reward 1 per step while the torso is beyond x = 5 (VIME)"},
      {CheetahTask::local_max_escape, "Planar cheetah on Bullet: 0 near the origin, -1 outside |x| <= 1, 100 from x = 5 (QXplore)"},
  };
  for (const auto& c : cheetahs) {
    const CheetahTask task = c.task;
    registry.add_env(BulletCheetah::id(task), c.summary, BulletCheetah::schema(task),
                     [task](const Params& p, const EnvContext&) -> std::unique_ptr<Env> {
                       return std::make_unique<BulletCheetah>(BulletCheetah::config_from(task, p));
                     });
  }
}
