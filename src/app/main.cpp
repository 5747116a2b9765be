// SPDX-License-Identifier: Apache-2.0
// Entry point of the followd binary.
#include "app/cli.hpp"

int main(int argc, char** argv) {
  return followd::app::run_main(argc, argv);
}
