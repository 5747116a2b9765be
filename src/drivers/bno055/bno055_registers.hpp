// SPDX-License-Identifier: Apache-2.0
// BNO055 registers, values and timings (../shared/hardware.md section 2; BST-BNO055-DS000-14 and Bosch's
// driver).
#pragma once

#include <array>
#include <cstdint>

#include "core/time.hpp"

namespace followd::bno055 {

// Page 0 registers.
constexpr std::uint8_t kChipId = 0x00;
constexpr std::uint8_t kPageId = 0x07;
constexpr std::uint8_t kGyrData = 0x14;  // X, Y, Z int16
constexpr std::uint8_t kEulData = 0x1A;
constexpr std::uint8_t kQuaData = 0x20;  // W, X, Y, Z int16
constexpr std::uint8_t kLiaData = 0x28;
constexpr std::uint8_t kGrvData = 0x2E;
constexpr std::uint8_t kTemp = 0x34;
constexpr std::uint8_t kCalibStat = 0x35;
constexpr std::uint8_t kSysStatus = 0x39;
constexpr std::uint8_t kSysErr = 0x3A;
constexpr std::uint8_t kUnitSel = 0x3B;
constexpr std::uint8_t kOprMode = 0x3D;
constexpr std::uint8_t kPwrMode = 0x3E;
constexpr std::uint8_t kSysTrigger = 0x3F;
constexpr std::uint8_t kAxisMapConfig = 0x41;
constexpr std::uint8_t kAxisMapSign = 0x42;
constexpr std::uint8_t kOffsets = 0x55;  // 22 bytes of offsets and radii, to 0x6A
constexpr std::size_t kOffsetsLength = 22;

constexpr std::uint8_t kChipIdValue = 0xA0;
constexpr std::uint8_t kModeConfig = 0x00;
constexpr std::uint8_t kModeImu = 0x08;
constexpr std::uint8_t kModeNdof = 0x0C;
constexpr std::uint8_t kPowerNormal = 0x00;
constexpr std::uint8_t kTriggerReset = 0x20;  // RST_SYS
// UNIT_SEL: m/s², rad/s, radians, °C, Android orientation (bit 7, as the Linux driver uses).
constexpr std::uint8_t kUnitSelValue = 0x86;
constexpr std::uint8_t kSysStatusFusionRunning = 5;

// Scale factors in the units UNIT_SEL selects.
constexpr double kQuaternionLsb = 16384.0;  // 2^14 per unit quaternion
constexpr double kGyroLsbPerRadps = 900.0;
constexpr double kAccelLsbPerMps2 = 100.0;

// Timings: the datasheet's switch times with margin, the Linux driver's reset wait, Adafruit's boot window.
constexpr TimeNs kToConfigNs = 25 * kNsPerMs;    // any mode → CONFIG: 19 ms
constexpr TimeNs kFromConfigNs = 20 * kNsPerMs;  // CONFIG → operating mode: 7 ms (Linux driver: 20 ms)
constexpr TimeNs kResetWaitNs = 650 * kNsPerMs;
constexpr TimeNs kBootWindowNs = 1000 * kNsPerMs;  // NAKs while booting are retried this long
constexpr TimeNs kRetryNs = 10 * kNsPerMs;

/// Axis remap placements P0..P7 (datasheet 3.4; Adafruit's enums): AXIS_MAP_CONFIG, AXIS_MAP_SIGN.
constexpr std::array<std::array<std::uint8_t, 2>, 8> kPlacements = {{
    {0x21, 0x04},
    {0x24, 0x00},
    {0x24, 0x06},
    {0x21, 0x02},
    {0x24, 0x03},
    {0x21, 0x01},
    {0x21, 0x07},
    {0x24, 0x05},
}};

}  // namespace followd::bno055
