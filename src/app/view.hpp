// SPDX-License-Identifier: Apache-2.0
// `followd view`: the detector's eyes, live. Runs each camera through the daemon's capture and the configured
// detector, draws what the detector found and rejected on the frame, and serves a read-only page of both
// cameras, their annotations, per-frame times and the detector's config keys (cpp-httplib, loopback by
// default). Nothing it serves changes anything.
#pragma once

#include <functional>
#include <string>

#include "core/config.hpp"
#include "core/result.hpp"
#include "runtime/devices.hpp"

namespace followd::app {

struct ViewOptions {
  std::string host = "127.0.0.1";
  int port = 8080;  // 0: any free port (the one chosen is printed)
  int jpeg_quality = 80;
};

/// "HOST:PORT", "HOST" or ":PORT" → options; an error names what is wrong.
[[nodiscard]] Status parse_bind(const std::string& text, ViewOptions& options);

/// Serves until `stop()` returns true (polled every 100 ms). `on_listening` gets the URL once the port is
/// bound. Returns an error when the address cannot be bound.
[[nodiscard]] Status run_view(const Config& config, runtime::DeviceFactory& devices,
                              const ViewOptions& options,
                              const std::function<void(const std::string& url)>& on_listening,
                              const std::function<bool()>& stop);

}  // namespace followd::app
