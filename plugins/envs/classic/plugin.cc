// SPDX-License-Identifier: MIT
// Registration of the classic envs: Pendulum, MountainCarContinuous, CartPole and DeepSea.
#include <memory>

#include "cartpole.h"
#include "deep_sea.h"
#include "mountain_car_continuous.h"
#include "pendulum.h"
#include "xplore/plugin.h"

XPLORE_PLUGIN("classic", "1.0.0", registry) {
  using namespace xplore;
  using namespace xplore::classic;

  registry.add_env("classic/Pendulum-v1", "Swing a pendulum upright and keep it there (Gym Pendulum-v1)",
                   Pendulum::schema(), [](const Params& p, const EnvContext&) -> std::unique_ptr<Env> {
                     return std::make_unique<Pendulum>(Pendulum::config_from(p));
                   });

  registry.add_env("classic/MountainCarContinuous-v0",
                   "Drive an underpowered car up a hill; +100 at the flag (Gym MountainCarContinuous-v0)",
                   MountainCarContinuous::schema(), [](const Params& p, const EnvContext&) -> std::unique_ptr<Env> {
                     return std::make_unique<MountainCarContinuous>(MountainCarContinuous::config_from(p));
                   });

  registry.add_env("classic/CartPole-v1", "Balance a pole on a cart by pushing it left or right (Gym CartPole-v1)",
                   CartPole::schema(), [](const Params& p, const EnvContext&) -> std::unique_ptr<Env> {
                     return std::make_unique<CartPole>(CartPole::config_from(p));
                   });

  registry.add_env("classic/DeepSea-v0", "bsuite DeepSea: an N x N grid where only going right every step pays",
                   DeepSea::schema(), [](const Params& p, const EnvContext&) -> std::unique_ptr<Env> {
                     return std::make_unique<DeepSea>(DeepSea::config_from(p));
                   });
}
