// SPDX-License-Identifier: MIT
// A small regression network with Adam and an optional soft target, for the ablations.
#pragma once

#include <span>
#include <string_view>
#include <vector>

#include "config.h"
#include "xplore/archive.h"
#include "xplore/nn/mlp.h"
#include "xplore/nn/optim.h"
#include "xplore/rng.h"

namespace xplore::qxplore {

// input_dim -> hidden x layers (ReLU) -> 1, trained on mean squared error.
class AuxNet {
 public:
  AuxNet() = default;
  // Builds and initialises the network from `init`; `with_target` adds a target copy.
  AuxNet(int input_dim, const AuxConfig& config, Rng init, bool with_target);

  // Outputs for `rows` inputs, valid until the next call on this network.
  std::span<const float> predict(const float* x, int rows);
  // The target network's outputs for `rows` inputs (needs with_target).
  std::span<const float> predict_target(const float* x, int rows);
  // One Adam step on mean (f(x) - y)^2; returns that loss before the step.
  float fit(const float* x, const float* y, int rows);
  // target <- (1 - tau) target + tau online.
  void soft_update(float tau);

  const nn::Mlp& net() const { return net_; }

  // Writes the network, its target and the Adam moments under "name/".
  void save(ArchiveWriter& out, std::string_view name) const;
  // Restores what save() wrote; throws ArchiveError on a shape mismatch.
  void load(const ArchiveReader& in, std::string_view name);

 private:
  nn::Mlp net_, target_;
  nn::Adam adam_;
  bool with_target_ = false;
  std::vector<float> dy_;  // rows, reused
};

}  // namespace xplore::qxplore
