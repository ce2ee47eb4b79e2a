# physics: a simulation of a plan on a synthetic work cell's exact shapes with Bullet, independent
# of the verifier: worldgen's boxes, cylinders and capsules as Bullet shapes, the Panda hand
# (plan/gripper.h) moved kinematically along the plan, grasps decided by the closing volume, the
# released object left to settle, the goal judged on where things come to rest. No Qt.
find_package(PkgConfig REQUIRED)
pkg_check_modules(GW_BULLET REQUIRED IMPORTED_TARGET bullet-float64)
gw_add_stage(physics
  USES core worldgen plan
  SOURCES bullet_shapes.cpp truth_simulation.cpp
  LINKS PkgConfig::GW_BULLET Eigen3::Eigen nlohmann_json::nlohmann_json)
