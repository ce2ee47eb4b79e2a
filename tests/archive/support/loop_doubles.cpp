// The loop tests' scripted backends and plans, shared with the archive tests that drive the loop.
#include "loop/support/scripted.cpp"
