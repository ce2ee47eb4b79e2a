// Where groundwork finds its other executables and its data, in the build tree and installed
// (docs/install.md). Everything is found from the running executable (/proc/self/exe), never from
// the current folder: an installed groundwork runs from any folder.
//   installed:  P/bin/groundwork with groundwork-gui and groundwork-bench-peers beside it,
//               P/share/groundwork/{prompts,samples,robots,settings,paper}
//   build tree: build/app/groundwork with groundwork-gui and groundwork-bench-peers beside it;
//               data from the source tree (resources/, prompts/) and ../shared beside it.
#pragma once

#include <string>

namespace gw::app {

// Kept by main() so that a command can hand the whole command line to another executable.
void rememberCommandLine(int argc, char** argv);

// Replaces this process with `executable` (groundwork-gui, groundwork-bench-peers), found beside
// this one, with the same arguments (argv[0] included). Returns only when it cannot:
// then it has printed why (naming where it looked) and the result is the exit code, 2.
int handOver(const char* executable);

// The folder of this executable (the target of /proc/self/exe); "" when unknown.
std::string executableFolder();

// share/groundwork of an installed tree (beside bin/), or "" when this executable is not installed.
std::string installedDataFolder();

// The organized colour PCD of the bundled sample (the PCL mug frame): the installed copy, else
// ../shared/data/pcd beside the source tree; "" when neither is there.
std::string samplePcd();

// The paper's table.json: the installed copy, else ../shared/paper beside the source tree; "" when
// neither is there.
std::string paperTableFile();

}  // namespace gw::app
