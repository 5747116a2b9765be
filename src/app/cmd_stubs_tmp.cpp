#include "app/cli.hpp"
namespace followd::app { int cmd_kobuki_sim(const Args&) { return 1; } int cmd_run(const Args&) { return 1; } }
