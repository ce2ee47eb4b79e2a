// The `bench` subcommands, each in its own file: perceive (one frame, with peers), lidar (a scan
// projected and scored) and loop (the supervision loop's overhead per iteration).
#pragma once

namespace gw::app {

int benchPerceive(int argc, char** argv);
int benchLidar(int argc, char** argv);
int benchLoop(int argc, char** argv);

}  // namespace gw::app
