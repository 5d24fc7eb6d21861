// SPDX-License-Identifier: MIT
// A loaded MuJoCo model and its data, owned together, with name look-ups that fail loudly.
#pragma once

#include <mujoco/mujoco.h>

#include <filesystem>
#include <memory>
#include <string>

#include "xplore/archive.h"

namespace xplore::mujoco {

class Sim {
 public:
  // Loads an MJCF file; throws std::runtime_error with MuJoCo's message when it fails.
  explicit Sim(const std::filesystem::path& mjcf);

  mjModel* model() const { return model_.get(); }
  mjData* data() const { return data_.get(); }

  // Resets the data to the model's reference state (clears warm starts and time too).
  void reset() { mj_resetData(model_.get(), data_.get()); }

  // Writes the whole physics state: time, qpos, qvel, act, the warm start, ctrl, applied
  // forces, mocap poses and user data (what MuJoCo 3's mj_getState calls the full state).
  void save(ArchiveWriter& out) const;
  // Restores what save wrote (all or nothing) and brings the derived quantities up to date.
  void load(const ArchiveReader& in);

  // The id of a named object of type `type`; throws std::runtime_error when it is absent.
  int id(mjtObj type, const std::string& name) const;
  // The qpos address of a named joint.
  int qpos_address(const std::string& joint) const;
  // The qvel (dof) address of a named joint.
  int dof_address(const std::string& joint) const;

 private:
  struct ModelDeleter {
    void operator()(mjModel* m) const { mj_deleteModel(m); }
  };
  struct DataDeleter {
    void operator()(mjData* d) const { mj_deleteData(d); }
  };
  std::string file_;
  std::unique_ptr<mjModel, ModelDeleter> model_;
  std::unique_ptr<mjData, DataDeleter> data_;
};

}  // namespace xplore::mujoco
