// SPDX-License-Identifier: Apache-2.0
// Names of the error codes, for messages.
#include "core/result.hpp"

namespace followd {

const char* errc_name(Errc code) {
  switch (code) {
    case Errc::kInvalidArgument:
      return "invalid argument";
    case Errc::kIo:
      return "I/O error";
    case Errc::kTimeout:
      return "timeout";
    case Errc::kNoDevice:
      return "no device";
    case Errc::kNoAck:
      return "no acknowledge";
    case Errc::kBusy:
      return "busy";
    case Errc::kProtocol:
      return "protocol error";
    case Errc::kUnsupported:
      return "unsupported";
    case Errc::kConfig:
      return "configuration error";
  }
  return "unknown error";
}

}  // namespace followd
