// The `bench` subcommands, each in its own file: perceive (one frame, with peers), lidar (a scan
// projected and scored), loop (the supervision loop's overhead per iteration), live (the
// workbench on a rosbridge stream at sensor rate) and view (the 3D view's frame rate).
#pragma once

namespace gw::app {

int benchPerceive(int argc, char** argv);
int benchLidar(int argc, char** argv);
int benchLoop(int argc, char** argv);
int benchLive(int argc, char** argv);
int benchView(int argc, char** argv);

}  // namespace gw::app
