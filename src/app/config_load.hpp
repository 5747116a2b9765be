// SPDX-License-Identifier: Apache-2.0
// Loading the config the way every subcommand does, and printing its errors.
#pragma once

#include "app/cli.hpp"
#include "core/config.hpp"

namespace followd::app {

ConfigLoader load_from_args(const CommonOptions& common);
/// Prints each error on stderr; returns whether there were none.
bool report_config_errors(const ConfigLoader& loader);

}  // namespace followd::app
