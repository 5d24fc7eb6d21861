// SPDX-License-Identifier: MIT
// Optimisers over a flat parameter span: Adam and RMSProp (plain or centred).
#pragma once

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "xplore/archive.h"
#include "xplore/pimpl.h"

namespace xplore::nn {

struct AdamConfig {
  float lr = 1e-3f;
  float beta1 = 0.9f;
  float beta2 = 0.999f;
  float eps = 1e-8f;
};

class Adam {
 public:
  Adam();
  XPLORE_PIMPL_MEMBERS(Adam);
  Adam(std::size_t num_params, AdamConfig config);
  // One step: params -= lr * mhat / (sqrt(vhat) + eps), PyTorch's formulation.
  void step(std::span<float> params, std::span<const float> grads);
  const AdamConfig& config() const;
  // Threads that share a step (1, the default: the caller alone); every parameter's update
  // is the same whichever thread makes it.
  void set_threads(int threads);
  // Steps taken so far (the t of the bias corrections).
  std::uint64_t steps() const;
  void save(ArchiveWriter& out, std::string_view name) const;
  void load(const ArchiveReader& in, std::string_view name);

 private:
  struct Impl;  // the moments, the step count and the thread budget (src/nn/optim.cc)
  Pimpl<Impl> impl_;
};

struct RmsPropConfig {
  float lr = 2.5e-4f;
  float decay = 0.95f;   // rho, the moving-average factor of squared gradients
  float eps = 1e-5f;
  float momentum = 0.0f;
  bool centered = true;  // divide by the variance (g2 - g^2), not the raw second moment
};

class RmsProp {
 public:
  RmsProp();
  XPLORE_PIMPL_MEMBERS(RmsProp);
  RmsProp(std::size_t num_params, RmsPropConfig config);
  // One step, PyTorch's RMSprop with alpha = decay: sq = decay sq + (1 - decay) g^2;
  // params -= lr g / (sqrt(sq [- mean^2 if centred]) + eps), through momentum if set.
  void step(std::span<float> params, std::span<const float> grads);
  const RmsPropConfig& config() const;
  void save(ArchiveWriter& out, std::string_view name) const;
  void load(const ArchiveReader& in, std::string_view name);

 private:
  struct Impl;  // the averages and the momentum (src/nn/optim.cc)
  Pimpl<Impl> impl_;
};

}  // namespace xplore::nn
