#include "app/cli.hpp"
namespace followd::app {
int cmd_run(const Args&) {
  return 1;
}
}  // namespace followd::app
