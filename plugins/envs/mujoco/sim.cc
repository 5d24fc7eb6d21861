// A loaded MuJoCo model and its data: loading with MuJoCo's error text, name look-ups.
#include "sim.h"

#include <stdexcept>

namespace xplore::mujoco {

Sim::Sim(const std::filesystem::path& mjcf) : file_(mjcf.string()) {
  char error[1024] = "";
  model_.reset(mj_loadXML(file_.c_str(), nullptr, error, sizeof error));
  if (!model_) throw std::runtime_error("cannot load MuJoCo model " + file_ + ": " + error);
  data_.reset(mj_makeData(model_.get()));
  if (!data_) throw std::runtime_error("cannot allocate MuJoCo data for " + file_);
}

int Sim::id(mjtObj type, const std::string& name) const {
  const int i = mj_name2id(model_.get(), type, name.c_str());
  if (i < 0) {
    throw std::runtime_error("MuJoCo model " + file_ + " has no " + mju_type2Str(type) + " named '" + name + "'");
  }
  return i;
}

int Sim::qpos_address(const std::string& joint) const { return model_->jnt_qposadr[id(mjOBJ_JOINT, joint)]; }

int Sim::dof_address(const std::string& joint) const { return model_->jnt_dofadr[id(mjOBJ_JOINT, joint)]; }

}  // namespace xplore::mujoco
