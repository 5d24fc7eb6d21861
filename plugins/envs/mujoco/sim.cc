// SPDX-License-Identifier: MIT
// A loaded MuJoCo model and its data: loading with MuJoCo's error text, name look-ups,
// saving and restoring the physics state.
#include "sim.h"

#include <algorithm>
#include <stdexcept>
#include <vector>

namespace xplore::mujoco {

Sim::Sim(const std::filesystem::path& mjcf) : file_(mjcf.string()) {
  char error[1024] = "";
  model_.reset(mj_loadXML(file_.c_str(), nullptr, error, sizeof error));
  if (!model_) throw std::runtime_error("cannot load MuJoCo model " + file_ + ": " + error);
  data_.reset(mj_makeData(model_.get()));
  if (!data_) throw std::runtime_error("cannot allocate MuJoCo data for " + file_);
}

namespace {

// the parts of mjData that make up the physics state, with their sizes in this model
struct StatePart {
  const char* name;
  mjtNum* data;
  int size;
};

std::vector<StatePart> state_parts(const mjModel* m, mjData* d) {
  return {{"time", &d->time, 1},
          {"qpos", d->qpos, m->nq},
          {"qvel", d->qvel, m->nv},
          {"act", d->act, m->na},
          {"qacc_warmstart", d->qacc_warmstart, m->nv},
          {"ctrl", d->ctrl, m->nu},
          {"qfrc_applied", d->qfrc_applied, m->nv},
          {"xfrc_applied", d->xfrc_applied, 6 * m->nbody},
          {"mocap_pos", d->mocap_pos, 3 * m->nmocap},
          {"mocap_quat", d->mocap_quat, 4 * m->nmocap},
          {"userdata", d->userdata, m->nuserdata}};
}

}  // namespace

void Sim::save(ArchiveWriter& out) const {
  for (const StatePart& p : state_parts(model_.get(), data_.get())) {
    out.put_doubles(std::string("mj_") + p.name, {p.data, static_cast<std::size_t>(p.size)});
  }
}

void Sim::load(const ArchiveReader& in) {
  // read every part before touching the data, so a bad archive changes nothing
  const auto parts = state_parts(model_.get(), data_.get());
  std::vector<std::vector<mjtNum>> values;
  for (const StatePart& p : parts) {
    values.emplace_back(static_cast<std::size_t>(p.size));
    in.get_doubles(std::string("mj_") + p.name, values.back());
  }
  auto write = [&] {
    for (std::size_t i = 0; i < parts.size(); ++i) std::copy(values[i].begin(), values[i].end(), parts[i].data);
  };
  write();
  // bring positions, velocities and contacts up to date for readers of the data. MuJoCo
  // 2.2's mj_forward writes to the state as well: it overwrites the warm start with its own
  // solution, and its mj_kinematics normalises every free and ball joint quaternion in qpos
  // in place, which is not idempotent in floating point (the last bits move on each pass).
  // The saved run's next mj_step starts from the saved bits, so the restored one must too:
  // the whole saved state goes back in over what mj_forward left.
  mj_forward(model_.get(), data_.get());
  write();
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
