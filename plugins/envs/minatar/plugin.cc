// SPDX-License-Identifier: MIT
// Registration of the MinAtar games: Breakout, Freeway, Asterix, Seaquest and Space Invaders.
#include <memory>
#include <span>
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

// Registers one game twice: NAME-v0 with MinAtar's full six actions and NAME-v1 with the
// game's minimal action set; `make_game` builds its rules from the ramping flag.
template <typename MakeGame>
void add_game(ComponentRegistry& registry, const std::string& name, const std::string& summary, bool ramps,
              std::span<const Action> minimal, MakeGame make_game) {
  for (const bool v1 : {false, true}) {
    const std::string id = name + (v1 ? "-v1" : "-v0");
    const std::span<const Action> actions = v1 ? minimal : std::span<const Action>(kAllActions);  // static arrays
    const std::string what = summary + (v1 ? "; MinAtar's minimal action set, Discrete(" +
                                                 std::to_string(actions.size()) + ")"
                                           : "; all six actions");
    registry.add_env(id, what, env_config_schema(ramps).schema(),
                     [id, make_game, actions, ramps](const Params& p, const EnvContext&) -> std::unique_ptr<Env> {
                       const EnvConfig c = env_config_schema(ramps).read(p);
                       return std::make_unique<GameEnv>(id, make_game(c.difficulty_ramping), c, actions);
                     });
  }
}

}  // namespace

XPLORE_PLUGIN("minatar", "1.0.0", registry) {
  add_game(registry, "minatar/Breakout", "MinAtar Breakout: a paddle bounces a ball into three rows of bricks (10x10x4)",
           false, kBreakoutActions, [](bool) { return std::make_unique<Breakout>(); });
  add_game(registry, "minatar/Freeway", "MinAtar Freeway: a chicken crosses eight lanes of traffic (10x10x7)", false,
           kFreewayActions, [](bool) { return std::make_unique<Freeway>(); });
  add_game(registry, "minatar/Asterix", "MinAtar Asterix: collect gold, dodge enemies, faster over time (10x10x4)",
           true, kAsterixActions, [](bool ramping) { return std::make_unique<Asterix>(ramping); });
  add_game(registry, "minatar/Seaquest",
           "MinAtar Seaquest: shoot enemies, rescue divers, surface for oxygen (10x10x10)", true, kSeaquestActions,
           [](bool ramping) { return std::make_unique<Seaquest>(ramping); });
  add_game(registry, "minatar/SpaceInvaders",
           "MinAtar Space Invaders: shoot a marching block of aliens that shoots back (10x10x6)", true,
           kSpaceInvadersActions, [](bool ramping) { return std::make_unique<SpaceInvaders>(ramping); });
}
