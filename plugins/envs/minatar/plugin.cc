// Registration of the MinAtar games: Breakout, Freeway, Asterix, Seaquest and Space Invaders.
#include <memory>
#include <string>

#include "asterix.h"
#include "breakout.h"
#include "freeway.h"
#include "game_env.h"
#include "seaquest.h"
#include "space_invaders.h"
#include "xplore/plugin.h"

namespace {

using namespace xplore;
using namespace xplore::minatar;

// Registers one game; `make_game` builds its rules from the ramping flag.
template <typename MakeGame>
void add_game(ComponentRegistry& registry, const std::string& id, const std::string& summary, bool ramps,
              MakeGame make_game) {
  registry.add_env(id, summary, env_schema(ramps), [id, make_game](const Params& p, const EnvContext&) -> std::unique_ptr<Env> {
    const EnvConfig c = env_config_from(p);
    return std::make_unique<GameEnv>(id, make_game(c.difficulty_ramping), c);
  });
}

}  // namespace

XPLORE_PLUGIN("minatar", "1.0.0", registry) {
  add_game(registry, "minatar/Breakout-v0", "MinAtar Breakout: a paddle bounces a ball into three rows of bricks (10x10x4)",
           false, [](bool) { return std::make_unique<Breakout>(); });
  add_game(registry, "minatar/Freeway-v0", "MinAtar Freeway: a chicken crosses eight lanes of traffic (10x10x7)", false,
           [](bool) { return std::make_unique<Freeway>(); });
  add_game(registry, "minatar/Asterix-v0", "MinAtar Asterix: collect gold, dodge enemies, faster over time (10x10x4)",
           true, [](bool ramping) { return std::make_unique<Asterix>(ramping); });
  add_game(registry, "minatar/Seaquest-v0",
           "MinAtar Seaquest: shoot enemies, rescue divers, surface for oxygen (10x10x10)", true,
           [](bool ramping) { return std::make_unique<Seaquest>(ramping); });
  add_game(registry, "minatar/SpaceInvaders-v0",
           "MinAtar Space Invaders: shoot a marching block of aliens that shoots back (10x10x6)", true,
           [](bool ramping) { return std::make_unique<SpaceInvaders>(ramping); });
}
