// SPDX-License-Identifier: Apache-2.0
// LIDAR-Lite v3HP registers and Garmin's preset configurations (../shared/hardware.md section 3).
#pragma once

#include <array>
#include <cstdint>

#include "core/time.hpp"

namespace followd::lidarlite {

constexpr std::uint8_t kAcqCommand = 0x00;
constexpr std::uint8_t kStatus = 0x01;
constexpr std::uint8_t kSigCountVal = 0x02;
constexpr std::uint8_t kAcqConfig = 0x04;
constexpr std::uint8_t kSignalStrength = 0x0E;
constexpr std::uint8_t kFullDelayHigh = 0x0F;  // distance in cm, big-endian, 0x0F then 0x10
constexpr std::uint8_t kFullDelayLow = 0x10;
constexpr std::uint8_t kRefCountVal = 0x12;
constexpr std::uint8_t kUnitIdHigh = 0x16;
constexpr std::uint8_t kThresholdBypass = 0x1C;

constexpr std::uint8_t kStatusBusy = 0x01;
constexpr std::uint8_t kMeasure = 0x01;  // what Garmin's v3HP library writes
constexpr std::uint8_t kMeasureBiasCorrected =
    0x04;  // the v3's bias-corrected measurement (unconfirmed on v3HP)
constexpr std::uint8_t kAcqConfigNoRefFilter = 0x10;

/// Garmin presets 0..6: SIG_COUNT_VAL, ACQ_CONFIG, REF_COUNT_VAL, THRESHOLD_BYPASS.
constexpr std::array<std::array<std::uint8_t, 4>, 7> kPresets = {{
    {0x80, 0x08, 0x05, 0x00},
    {0x1D, 0x08, 0x03, 0x00},
    {0x80, 0x00, 0x03, 0x00},
    {0xFF, 0x08, 0x05, 0x00},
    {0x80, 0x08, 0x05, 0x80},
    {0x80, 0x08, 0x05, 0xB0},
    {0x04, 0x01, 0x03, 0x00},
}};

constexpr TimeNs kPowerUpNs = 22 * kNsPerMs;  // re-initialisation after power-up or reset
constexpr double kMaxRangeM = 40.0;
constexpr std::uint8_t kMinSignal = 10;  // below this the reading is flagged invalid

}  // namespace followd::lidarlite
