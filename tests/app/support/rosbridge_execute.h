// `groundwork execute --robot rosbridge` against the in-process rosbridge test peer
// (tests/rosbridge/support), for the command-line tests of execution on a ROS robot.
#pragma once

#include "support/groundwork_process.h"
#include "support/rosbridge_test_server.h"

#include <nlohmann/json.hpp>

#include <QStringList>

#include <vector>

namespace gw::test {

// Runs `groundwork ARGS --robot rosbridge --url <server> --timeout 60` with the event loop turning
// (the peer answers in this process) and records in `statuses` every status the robot published on
// /groundwork/status, as a second subscriber sees them; waits `settleMs` after the exit for a
// status still on its way. exitCode -1 when the subscriber could not connect or the run did not
// end within 2 minutes.
Run executeOnRosbridge(RosbridgeTestServer& server, const QStringList& args, std::vector<nlohmann::json>& statuses,
                       int settleMs);

}  // namespace gw::test
