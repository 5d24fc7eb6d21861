// SPDX-License-Identifier: MIT
// The SDK's compute threads inside libxplore_sdk: the public pool of xplore/nn/parallel.h,
// under the name the layers use.
#pragma once

#include "xplore/nn/parallel.h"

namespace xplore::nn::detail {

using xplore::nn::kMaxThreads;
using xplore::nn::parallel_for;
using xplore::nn::PartFn;

}  // namespace xplore::nn::detail
