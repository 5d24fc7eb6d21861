// SPDX-License-Identifier: MIT
// The cheetah on Bullet: a fixed-base btMultiBody whose first two links are massless
// prismatic joints (rootx, rootz) and whose third, a revolute joint about y (rooty),
// carries the torso; the six legs hang from it. Springs and dampers are joint torques
// computed before every substep; MuJoCo's armature is a geared rotor per leg joint (six
// more links, each tied to its joint by a btMultiBodyGearConstraint); limits are
// btMultiBodyJointLimitConstraints.
#include "cheetah.h"

#include <btBulletDynamicsCommon.h>

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyGearConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "../mujoco/cheetah_rewards.h"
#include "cheetah_figures.h"

namespace xplore::bullet {
namespace {

constexpr int kRootLinks = 3;  // rootx, rootz, rooty (the torso)
constexpr int kLinks = kRootLinks + 6;
// MuJoCo's armature as a geared rotor per leg joint: a link on the joint's parent, at the
// hinge, spinning kRotorGear times as fast as the joint (a btMultiBodyGearConstraint), of
// inertia armature / gear^2: the joint sees the armature, the parent only armature / gear
constexpr double kRotorGear = 10.0;
constexpr int kAllLinks = kLinks + 6;
constexpr int kTorsoLink = 2;
// collision groups: the body touches the floor only (MuJoCo's contype/conaffinity)
constexpr int kFloorGroup = 1, kBodyGroup = 2;

// the angle phi of the principal frame Ry(phi) of an x-z inertia block (ixz the tensor entry)
double principal_angle(const MassProperties& p) {
  // in the frame rotated by phi the off-diagonal entry is
  // ixz cos 2phi + (ixx - izz)/2 sin 2phi (Ry(phi) maps x to (cos, 0, -sin))
  return 0.5 * std::atan2(-2.0 * p.ixz, p.ixx - p.izz);
}

btVector3 rotate_y(double angle, double x, double z) {
  // Ry(angle)^T (x, 0, z): a body-frame vector in the frame rotated by angle about y
  const double c = std::cos(angle), s = std::sin(angle);
  return btVector3(c * x - s * z, 0.0, s * x + c * z);
}

}  // namespace

// Everything Bullet owns for one episode; destroyed in reverse order of construction.
struct BulletCheetah::World {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btMultiBodyConstraintSolver solver;
  btMultiBodyDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};
  std::unique_ptr<btMultiBody> body;
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders;
  std::vector<std::unique_ptr<btMultiBodyJointLimitConstraint>> limits;
  std::vector<std::unique_ptr<btMultiBodyGearConstraint>> gears;
  std::unique_ptr<btCollisionObject> floor;
  btAlignedObjectArray<btQuaternion> scratch_q;
  btAlignedObjectArray<btVector3> scratch_m;
  std::array<double, 7> frame_angle{};  // each body's principal frame, Ry(angle) of its body frame
  std::array<MassProperties, 7> props{};

  ~World() {
    for (auto& l : limits) world.removeMultiBodyConstraint(l.get());
    for (auto& g : gears) world.removeMultiBodyConstraint(g.get());
    for (auto& c : colliders) world.removeCollisionObject(c.get());
    if (floor) world.removeCollisionObject(floor.get());
    if (body) world.removeMultiBody(body.get());
  }

  void sync_colliders() {
    body->updateCollisionObjectWorldTransforms(scratch_q, scratch_m);
  }
};

const char* BulletCheetah::id(CheetahTask task) {
  switch (task) {
    case CheetahTask::run: return "bullet/HalfCheetah-v2";
    case CheetahTask::sparse: return "bullet/SparseHalfCheetah-v1";
    case CheetahTask::local_max_escape: return "bullet/LocalMaxEscape-v1";
  }
  return "bullet/HalfCheetah-v2";
}

const ConfigSchema<BulletCheetah::Config>& BulletCheetah::config_schema(CheetahTask task) {
  static const auto with_model_dir = [](CheetahTask t) {
    ConfigSchema<Config> s = cheetah_task_schema<Config>(t);
    // the MuJoCo tasks' last parameter, so their manifests (resolved ones too) load here
    s.unbound().add_string("model_dir", "",
                           "must stay empty: the Bullet model is built in code (kept for MuJoCo manifests)");
    return s;
  };
  static const ConfigSchema<Config> schemas[] = {with_model_dir(CheetahTask::run), with_model_dir(CheetahTask::sparse),
                                                 with_model_dir(CheetahTask::local_max_escape)};
  return schemas[static_cast<int>(task)];
}

BulletCheetah::Config BulletCheetah::config_from(CheetahTask task, const Params& p) {
  if (!p.get_string("model_dir").empty()) {
    throw ParamError("model_dir", "the Bullet cheetah has no model file; leave model_dir empty");
  }
  return config_schema(task).read(p);
}

BulletCheetah::BulletCheetah(Config config) : config_(config), episode_(id(config.task)) {
  const float big = std::numeric_limits<float>::max();
  spec_.observation = Space::box(kObservationDim, -big, big);
  spec_.action = Space::box(kActionDim, -1.0f, 1.0f);
  spec_.max_episode_steps = config_.max_episode_steps;
  spec_.episode_measures = {"x_max", "x_min"};
  build_world(start_qpos_, start_qvel_);
}

BulletCheetah::~BulletCheetah() = default;

void BulletCheetah::build_world(std::span<const double> qpos, std::span<const double> qvel) {
  world_.reset();  // the old world goes first: nothing of it may reach the new one
  auto w = std::make_unique<World>();
  w->world.setGravity(btVector3(0, 0, kGravity));
  btContactSolverInfo& info = w->world.getSolverInfo();
  info.m_numIterations = 10;

  w->props = mass_properties();
  for (int b = 0; b < 7; ++b) w->frame_angle[b] = principal_angle(w->props[b]);

  // the fixed base sits at the torso's reference position (0, 0, 0.7)
  w->body = std::make_unique<btMultiBody>(kAllLinks, 0.0, btVector3(0, 0, 0), true, false);
  btMultiBody& mb = *w->body;
  mb.setBaseWorldTransform(btTransform(btQuaternion::getIdentity(), btVector3(0, 0, kTorsoHeight)));
  const btVector3 zero(0, 0, 0);
  const btQuaternion same = btQuaternion::getIdentity();
  mb.setupPrismatic(0, 0.0, zero, -1, same, btVector3(1, 0, 0), zero, zero, true);
  mb.setupPrismatic(1, 0.0, zero, 0, same, btVector3(0, 0, 1), zero, zero, true);

  // inertia in a body's principal frame (plus `armature` about the hinge, y: unused, the
  // rotors carry the armature)
  auto principal_inertia = [&](int b, double armature) {
    const MassProperties& p = w->props[b];
    const double phi = w->frame_angle[b], c = std::cos(phi), s = std::sin(phi);
    // Ry(phi)^T I Ry(phi) in the x-z block; the off-diagonal entry vanishes by the choice of phi
    const double ixx = c * c * p.ixx + s * s * p.izz - 2 * c * s * p.ixz;
    const double izz = s * s * p.ixx + c * c * p.izz + 2 * c * s * p.ixz;
    return btVector3(ixx, p.iyy + armature, izz);
  };
  {
    const MassProperties& t = w->props[0];
    const double phi = w->frame_angle[0];
    mb.setupRevolute(kTorsoLink, t.mass, principal_inertia(0, 0.0), 1, btQuaternion(btVector3(0, 1, 0), -phi),
                     btVector3(0, 1, 0), zero, rotate_y(phi, t.cx, t.cz), true);
  }
  for (int i = 0; i < 6; ++i) {
    const Segment& seg = kSegments[i];
    const int b = i + 1, parent_body = seg.parent + 1;
    const int link = kRootLinks + i, parent_link = seg.parent < 0 ? kTorsoLink : kRootLinks + seg.parent;
    const MassProperties& p = w->props[b];
    const MassProperties& pp = w->props[parent_body];
    const double phi = w->frame_angle[b], parent_phi = w->frame_angle[parent_body];
    mb.setupRevolute(link, p.mass, principal_inertia(b, 0.0), parent_link,
                     btQuaternion(btVector3(0, 1, 0), parent_phi - phi), btVector3(0, 1, 0),
                     rotate_y(parent_phi, seg.x - pp.cx, seg.z - pp.cz), rotate_y(phi, p.cx, p.cz), true);
  }
  {
    const double ir = kArmature / (kRotorGear * kRotorGear);
    for (int i = 0; i < 6; ++i) {
      const Segment& seg = kSegments[i];
      const int parent_body = seg.parent + 1;
      const int parent_link = seg.parent < 0 ? kTorsoLink : kRootLinks + seg.parent;
      const MassProperties& pp = w->props[parent_body];
      const double parent_phi = w->frame_angle[parent_body];
      mb.setupRevolute(kLinks + i, 1e-3, btVector3(ir, ir, ir), parent_link, btQuaternion::getIdentity(), btVector3(0, 1, 0),
                       rotate_y(parent_phi, seg.x - pp.cx, seg.z - pp.cz), zero, true);
    }
  }
  mb.finalizeMultiDof();
  mb.setLinearDamping(0.0);
  mb.setAngularDamping(0.0);
  mb.setMaxCoordinateVelocity(1e6);
  mb.setMaxAppliedImpulse(1e6);
  mb.setHasSelfCollision(false);
  mb.setCanSleep(false);
  w->world.addMultiBody(&mb, kBodyGroup, kFloorGroup);

  // colliders: each body's capsules placed in its principal frame
  auto add_capsule = [&](btCompoundShape& compound, int b, const Capsule& c) {
    auto capsule = std::make_unique<btCapsuleShapeZ>(kRadius, 2.0 * c.half_length);
    const MassProperties& p = w->props[b];
    const double phi = w->frame_angle[b];
    btTransform local(btQuaternion(btVector3(0, 1, 0), c.tilt - phi), rotate_y(phi, c.x - p.cx, c.z - p.cz));
    compound.addChildShape(local, capsule.get());
    w->shapes.push_back(std::move(capsule));
  };
  for (int b = 0; b < 7; ++b) {
    auto compound = std::make_unique<btCompoundShape>();
    if (b == 0) {
      add_capsule(*compound, 0, kTorsoCapsule);
      add_capsule(*compound, 0, kHeadCapsule);
    } else {
      add_capsule(*compound, b, kSegments[b - 1].capsule);
    }
    const int link = b == 0 ? kTorsoLink : kRootLinks + b - 1;
    auto collider = std::make_unique<btMultiBodyLinkCollider>(&mb, link);
    collider->setCollisionShape(compound.get());
    collider->setFriction(kFriction);  // Bullet multiplies the two frictions: 0.4 x 1
    collider->setRestitution(0.0);
    w->world.addCollisionObject(collider.get(), kBodyGroup, kFloorGroup);
    mb.getLink(link).m_collider = collider.get();
    w->shapes.push_back(std::move(compound));
    w->colliders.push_back(std::move(collider));
  }

  auto plane = std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), 0.0);
  w->floor = std::make_unique<btCollisionObject>();
  w->floor->setCollisionShape(plane.get());
  w->floor->setFriction(1.0);
  w->floor->setRestitution(0.0);
  w->world.addCollisionObject(w->floor.get(), kFloorGroup, kBodyGroup);
  w->shapes.push_back(std::move(plane));

  for (int i = 0; i < 6; ++i) {
    auto limit = std::make_unique<btMultiBodyJointLimitConstraint>(&mb, kRootLinks + i, kSegments[i].lower,
                                                                    kSegments[i].upper);
    w->world.addMultiBodyConstraint(limit.get());
    w->limits.push_back(std::move(limit));
  }

  for (int i = 0; i < kNq; ++i) {
    mb.setJointPos(i, qpos[i]);
    mb.setJointVel(i, qvel[i]);
  }
  {
    for (int i = 0; i < 6; ++i) {
      mb.setJointPos(kLinks + i, kRotorGear * qpos[kRootLinks + i]);
      mb.setJointVel(kLinks + i, kRotorGear * qvel[kRootLinks + i]);
      auto gear = std::make_unique<btMultiBodyGearConstraint>(&mb, kLinks + i, &mb, kRootLinks + i, zero, zero,
                                                               btMatrix3x3::getIdentity(), btMatrix3x3::getIdentity());
      gear->setGearRatio(-kRotorGear);  // rows: qdot_rotor - gear qdot_joint = 0
      gear->setMaxAppliedImpulse(1e6);
      gear->setErp(0.2);
      w->world.addMultiBodyConstraint(gear.get());
      w->gears.push_back(std::move(gear));
    }
  }
  mb.forwardKinematics(w->scratch_q, w->scratch_m);
  w->sync_colliders();
  world_ = std::move(w);
}

void BulletCheetah::reset(std::optional<std::uint64_t> seed, std::span<float> observation) {
  episode_.check_size("observation buffer", observation.size(), kObservationDim);
  if (seed) rng_ = Rng(*seed);
  // Gym's start, drawn in the MuJoCo plugin's order: qpos0 + U(-s, s), then qvel = s N(0, 1)
  const auto s = static_cast<float>(config_.reset_noise_scale);
  for (int i = 0; i < kNq; ++i) start_qpos_[i] = rng_.uniform(-s, s);
  for (int i = 0; i < kNq; ++i) start_qvel_[i] = s * rng_.normal();
  actions_.clear();
  build_world(start_qpos_, start_qvel_);
  x_max_ = x_min_ = x();
  episode_.begin();
  write_observation(observation);
}

void BulletCheetah::substeps(std::span<const float> action) {
  btMultiBody& mb = *world_->body;
  for (int k = 0; k < kFrameSkip; ++k) {
    for (int i = 0; i < 6; ++i) {
      const Segment& seg = kSegments[i];
      const int link = kRootLinks + i;
      // motor, spring about 0, damper: MuJoCo's passive forces, explicit here
      const double tau = seg.gear * action[i] - seg.stiffness * mb.getJointPos(link) - seg.damping * mb.getJointVel(link);
      mb.addJointTorque(link, tau);
    }
    world_->world.stepSimulation(kTimestep, 0, kTimestep);
  }
}

StepResult BulletCheetah::step(std::span<const float> action, std::span<float> observation) {
  episode_.check_step(action, kActionDim, observation, kObservationDim);
  episode_.check_finite(action);
  std::array<float, kActionDim> a;
  for (int i = 0; i < kActionDim; ++i) a[i] = std::clamp(action[i], -1.0f, 1.0f);
  const double x_before = x();
  substeps(a);
  actions_.insert(actions_.end(), a.begin(), a.end());
  StepResult r;
  const double x_after = x();
  r.reward = static_cast<float>(reward(x_before, x_after, a));
  x_max_ = std::max(x_max_, x_after);
  x_min_ = std::min(x_min_, x_after);
  r.truncated = episode_.count_step(config_.max_episode_steps);
  episode_.end_if(r.truncated);
  write_observation(observation);
  return r;
}

bool BulletCheetah::save_state(ArchiveWriter& out) const {
  episode_.save(out);
  out.put_rng("rng", rng_);
  out.put_doubles("start_qpos", start_qpos_);
  out.put_doubles("start_qvel", start_qvel_);
  out.put_floats("actions", actions_);
  const auto q = qpos(), v = qvel();
  out.put_doubles("qpos", q);
  out.put_doubles("qvel", v);
  out.put_f64("x_max", x_max_);
  out.put_f64("x_min", x_min_);
  return true;
}

void BulletCheetah::load_state(const ArchiveReader& in) {
  // read everything before changing anything, so a bad archive leaves the env as it was
  EpisodeGuard episode = episode_;
  episode.load(in);
  Rng rng;
  in.get_rng("rng", rng);
  std::array<double, kNq> start_q, start_v, q, v;
  in.get_doubles("start_qpos", start_q);
  in.get_doubles("start_qvel", start_v);
  in.get_doubles("qpos", q);
  in.get_doubles("qvel", v);
  std::vector<float> actions = in.get_float_vector("actions");
  if (actions.size() % kActionDim != 0) throw ArchiveError(episode_.env_id() + ": the saved action log is not whole steps");
  for (float a : actions) {
    if (!std::isfinite(a)) throw ArchiveError(episode_.env_id() + ": the saved action log holds a non-finite value");
  }

  // replay: the same world from the same start under the same actions gives the same bits,
  // contact caches and warm starts included
  build_world(start_q, start_v);
  double x_max = x(), x_min = x();
  for (std::size_t t = 0; t < actions.size(); t += kActionDim) {
    substeps(std::span<const float>(actions).subspan(t, kActionDim));
    x_max = std::max(x_max, x());
    x_min = std::min(x_min, x());
  }
  // the saved reach where there is one (states saved before the env measured have none)
  if (in.has("x_max")) {
    x_max = in.get_f64("x_max");
    x_min = in.get_f64("x_min");
  }
  if (qpos() != q || qvel() != v) {
    // another build or machine: go on from the saved joint state (closely, not bit for bit)
    btMultiBody& mb = *world_->body;
    for (int i = 0; i < kNq; ++i) {
      mb.setJointPos(i, q[i]);
      mb.setJointVel(i, v[i]);
    }
    mb.forwardKinematics(world_->scratch_q, world_->scratch_m);
    world_->sync_colliders();
  }
  start_qpos_ = start_q;
  start_qvel_ = start_v;
  actions_ = std::move(actions);
  episode_ = std::move(episode);
  rng_ = rng;
  x_max_ = x_max;
  x_min_ = x_min;
}

void BulletCheetah::measure_episode(std::span<double> out) const {
  episode_.check_size("measure buffer", out.size(), 2);
  out[0] = x_max_;
  out[1] = x_min_;
}

double BulletCheetah::reward(double x_before, double x_after, std::span<const float> action) const {
  switch (config_.task) {
    case CheetahTask::run: return mujoco::run_reward(x_before, x_after, kDt, action);
    case CheetahTask::sparse: return mujoco::sparse_reward(x_after, config_.goal_x, config_.symmetric);
    case CheetahTask::local_max_escape: return mujoco::local_max_escape_reward(x_after);
  }
  return 0.0;
}

void BulletCheetah::set_state(std::span<const double> qpos, std::span<const double> qvel) {
  episode_.check_running("set_state()");
  episode_.check_size("qpos", qpos.size(), kNq);
  episode_.check_size("qvel", qvel.size(), kNq);
  std::copy(qpos.begin(), qpos.end(), start_qpos_.begin());
  std::copy(qvel.begin(), qvel.end(), start_qvel_.begin());
  actions_.clear();
  build_world(start_qpos_, start_qvel_);
}

std::array<double, BulletCheetah::kNq> BulletCheetah::qpos() const {
  std::array<double, kNq> q;
  for (int i = 0; i < kNq; ++i) q[i] = world_->body->getJointPos(i);
  return q;
}

std::array<double, BulletCheetah::kNq> BulletCheetah::qvel() const {
  std::array<double, kNq> v;
  for (int i = 0; i < kNq; ++i) v[i] = world_->body->getJointVel(i);
  return v;
}

bool BulletCheetah::render(int width, int height, Frame& frame) {
  width = std::clamp(width, 16, 4096) & ~1;
  height = std::clamp(height, 16, 4096) & ~1;
  frame.width = width;
  frame.height = height;
  frame.rgb.assign(static_cast<std::size_t>(width) * height * 3, 0);
  // the view: 2.2 m of height, the floor 0.4 m above the bottom edge, centred on the torso
  const double scale = height / 2.2, centre_x = x(), bottom_z = -0.4;
  auto to_world = [&](int px, int py, double& wx, double& wz) {
    wx = centre_x + (px + 0.5 - width / 2.0) / scale;
    wz = bottom_z + (height - py - 0.5) / scale;
  };
  for (int py = 0; py < height; ++py) {
    for (int px = 0; px < width; ++px) {
      double wx, wz;
      to_world(px, py, wx, wz);
      std::uint8_t* c = &frame.rgb[(static_cast<std::size_t>(py) * width + px) * 3];
      if (wz < 0) {  // floor: stripes every 0.5 m, so progress shows
        const bool dark = static_cast<long long>(std::floor(wx / 0.5)) % 2 != 0;
        c[0] = dark ? 50 : 77;
        c[1] = dark ? 64 : 89;
        c[2] = dark ? 77 : 102;
      } else {
        const double t = std::min(1.0, wz / 2.0);
        c[0] = static_cast<std::uint8_t>(102 * (1 - t));
        c[1] = static_cast<std::uint8_t>(153 * (1 - t));
        c[2] = static_cast<std::uint8_t>(204 * (1 - t) + 40 * t);
      }
    }
  }
  // every capsule as the set of pixels within its radius of its axis segment
  auto draw = [&](int b, const Capsule& cap) {
    const MassProperties& p = world_->props[b];
    const double phi = world_->frame_angle[b];
    const int link = b == 0 ? kTorsoLink : kRootLinks + b - 1;
    const btVector3 centre = rotate_y(phi, cap.x - p.cx, cap.z - p.cz);
    const btVector3 axis = rotate_y(phi, std::sin(cap.tilt), std::cos(cap.tilt));
    const btVector3 a = world_->body->localPosToWorld(link, centre - cap.half_length * axis);
    const btVector3 e = world_->body->localPosToWorld(link, centre + cap.half_length * axis);
    const double ax = a.x(), az = a.z(), dx = e.x() - ax, dz = e.z() - az, len2 = dx * dx + dz * dz;
    const double r = kRadius;
    const int x0 = std::max(0, static_cast<int>((std::min(ax, e.x()) - r - centre_x) * scale + width / 2.0) - 1);
    const int x1 = std::min(width - 1, static_cast<int>((std::max(ax, e.x()) + r - centre_x) * scale + width / 2.0) + 1);
    const int y0 = std::max(0, static_cast<int>(height - (std::max(az, e.z()) + r - bottom_z) * scale) - 1);
    const int y1 = std::min(height - 1, static_cast<int>(height - (std::min(az, e.z()) - r - bottom_z) * scale) + 1);
    for (int py = y0; py <= y1; ++py) {
      for (int px = x0; px <= x1; ++px) {
        double wx, wz;
        to_world(px, py, wx, wz);
        const double s = len2 > 0 ? std::clamp(((wx - ax) * dx + (wz - az) * dz) / len2, 0.0, 1.0) : 0.0;
        const double qx = ax + s * dx - wx, qz = az + s * dz - wz;
        if (qx * qx + qz * qz <= r * r) {
          std::uint8_t* c = &frame.rgb[(static_cast<std::size_t>(py) * width + px) * 3];
          c[0] = 204;
          c[1] = 153;
          c[2] = 102;
        }
      }
    }
  };
  draw(0, kTorsoCapsule);
  draw(0, kHeadCapsule);
  for (int i = 0; i < 6; ++i) draw(i + 1, kSegments[i].capsule);
  return true;
}

double BulletCheetah::x() const { return world_->body->getJointPos(0); }

double BulletCheetah::torso_height() const { return kTorsoHeight + world_->body->getJointPos(1); }

std::array<double, 3> BulletCheetah::body_com(int b) const {
  const int link = b == 0 ? kTorsoLink : kRootLinks + b - 1;
  const btVector3 p = world_->body->localPosToWorld(link, btVector3(0, 0, 0));
  return {p.x(), p.y(), p.z()};
}

int BulletCheetah::contact_points() const {
  int n = 0;
  btDispatcher* d = world_->world.getDispatcher();
  for (int i = 0; i < d->getNumManifolds(); ++i) n += d->getManifoldByIndexInternal(i)->getNumContacts();
  return n;
}

void BulletCheetah::write_observation(std::span<float> observation) const {
  const auto q = qpos(), v = qvel();
  for (int i = 1; i < kNq; ++i) observation[i - 1] = static_cast<float>(q[i]);
  for (int i = 0; i < kNq; ++i) observation[8 + i] = static_cast<float>(v[i]);
}

}  // namespace xplore::bullet
