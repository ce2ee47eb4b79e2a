# task: the operator's task text read into the intents it names ("pick up the mug, then put it on
# the plate"), abstract requests rewritten as the concrete task, and the word rules both readers
# share (hanging, grasping at the top). Read by the offline planner (models/) and by the goal
# reader of the verifier (plan/goal.h): pure text work, no HTTP and no Qt, so the verifier links
# no libcurl.
gw_add_stage(task
  USES core
  SOURCES task_parser.cpp
  LINKS Eigen3::Eigen)
