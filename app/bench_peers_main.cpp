// groundwork-bench-peers: `bench perceive --peers`, which links the peer pipelines (PCL's
// unorganized one and, when built with it, Open3D's). `groundwork` hands it over with the same
// arguments (commands/locations.h), so that no other command loads Open3D.
#include "commands/bench.h"
#include "numbers_locale.h"

#include <cstdio>
#include <cstring>

int main(int argc, char** argv) {
  if (argc >= 3 && std::strcmp(argv[1], "bench") == 0 && std::strcmp(argv[2], "perceive") == 0)
    return gw::app::benchPerceive(argc - 2, argv + 2);
  std::fprintf(stderr, "groundwork-bench-peers: runs bench perceive --peers (the other commands: groundwork --help)\n");
  return 2;
}
