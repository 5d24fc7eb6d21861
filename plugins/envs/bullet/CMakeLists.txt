# SPDX-License-Identifier: MIT
# The Bullet envs plugin: the cheetah tasks on Bullet 3.24 (Debian's libbullet-dev), in
# double precision (Debian ships the *-float64 libraries beside the float ones).
# packaging/setup.sh installs it; to build without this plugin, pass
# -DXPLORE_EXCLUDE_PLUGINS=bullet.
find_path(BULLET_FLOAT64_INCLUDE_DIR btBulletDynamicsCommon.h PATH_SUFFIXES bullet)
find_library(BULLET_DYNAMICS_FLOAT64 BulletDynamics-float64)
find_library(BULLET_COLLISION_FLOAT64 BulletCollision-float64)
find_library(BULLET_LINEARMATH_FLOAT64 LinearMath-float64)
if(NOT BULLET_FLOAT64_INCLUDE_DIR OR NOT BULLET_DYNAMICS_FLOAT64 OR NOT BULLET_COLLISION_FLOAT64
   OR NOT BULLET_LINEARMATH_FLOAT64)
  message(FATAL_ERROR "xplore: Bullet (double precision) not found (run packaging/setup.sh: libbullet-dev), "
                      "or leave the plugin out with -DXPLORE_EXCLUDE_PLUGINS=bullet")
endif()

# one target for the plugin, its unit tests and the benchmark; the define must match the
# libraries (btScalar is double in the *-float64 builds)
add_library(bullet_physics INTERFACE IMPORTED GLOBAL)
set_target_properties(bullet_physics PROPERTIES
  INTERFACE_INCLUDE_DIRECTORIES "${BULLET_FLOAT64_INCLUDE_DIR}"
  INTERFACE_COMPILE_DEFINITIONS "BT_USE_DOUBLE_PRECISION"
  INTERFACE_LINK_LIBRARIES "${BULLET_DYNAMICS_FLOAT64};${BULLET_COLLISION_FLOAT64};${BULLET_LINEARMATH_FLOAT64}")
add_library(bullet::bullet ALIAS bullet_physics)

xplore_add_plugin(bullet SOURCES
  plugin.cc
  cheetah.cc
  cheetah_figures.cc
  LIBRARIES bullet_physics)

xplore_add_conformance_tests(bullet)
