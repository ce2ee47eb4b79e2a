# robot: the arm side, free of Qt: the kinematic model (Orocos KDL; Panda from DH, others from
# URDF through urdfdom, the KDL chain built as kdl_parser builds it, without kdl_parser's ROS
# libraries), the simulated arm, and the approvals every path to an arm must pass (the approval
# unit, its per-user ledger of used approvals in SQLite through the archive's database layer).
# urdfdom's model library is linked by name.
find_library(GW_URDFDOM_MODEL_LIB urdfdom_model REQUIRED)
file(GLOB _robot_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
gw_add_stage(robot
  USES core plan archive
  SOURCES ${_robot_sources}
  LINKS orocos-kdl ${GW_URDFDOM_MODEL_LIB}
        Eigen3::Eigen nlohmann_json::nlohmann_json)
