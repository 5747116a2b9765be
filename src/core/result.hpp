// SPDX-License-Identifier: Apache-2.0
// Result<T>: the value of an operation that touches hardware or input, or the error that names what went
// wrong.
#pragma once

#include <cassert>
#include <string>
#include <utility>
#include <variant>

namespace followd {

enum class Errc {
  kInvalidArgument,  // bad input from a caller, a file or the command line
  kIo,               // an OS call failed
  kTimeout,          // a bounded wait ran out
  kNoDevice,         // the device is absent or was unplugged
  kNoAck,            // an I2C target did not acknowledge
  kBusy,             // the device or bus is busy / arbitration lost
  kProtocol,         // the device answered something the protocol does not allow
  kUnsupported,      // the device cannot do what was asked
  kConfig,           // a configuration value is wrong
};

const char* errc_name(Errc code);

struct Error {
  Errc code;
  std::string message;
};

template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}      // NOLINT(google-explicit-constructor): mirrors std::expected
  Result(Error error) : v_(std::move(error)) {}  // NOLINT(google-explicit-constructor)

  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }
  T& value() {
    assert(ok());
    return std::get<0>(v_);
  }
  const T& value() const {
    assert(ok());
    return std::get<0>(v_);
  }
  T& operator*() { return value(); }
  const T& operator*() const { return value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  const Error& error() const {
    assert(!ok());
    return std::get<1>(v_);
  }

 private:
  std::variant<T, Error> v_;
};

/// Result of an operation that has no value.
template <>
class [[nodiscard]] Result<void> {
 public:
  Result() = default;
  Result(Error error) : error_(std::move(error)), ok_(false) {}  // NOLINT(google-explicit-constructor)
  bool ok() const { return ok_; }
  explicit operator bool() const { return ok_; }
  const Error& error() const {
    assert(!ok_);
    return error_;
  }

 private:
  Error error_{Errc::kIo, {}};
  bool ok_ = true;
};

using Status = Result<void>;

inline Error make_error(Errc code, std::string message) {
  return Error{code, std::move(message)};
}

}  // namespace followd
