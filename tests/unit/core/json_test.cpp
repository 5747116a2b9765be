// SPDX-License-Identifier: Apache-2.0
// The JSON writer: nesting and separators, escaping, non-finite numbers as null.
#include "core/json.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace followd {
namespace {

TEST(Json, ObjectsArraysAndScalars) {
  JsonWriter j(4);
  j.begin_object().field("range_m", 1.23456).field("ticks", std::uint64_t{42}).field("ok", true);
  j.key("list").begin_array().value(1).value("two").begin_object().end_object().end_array();
  j.key("none").null().end_object();
  EXPECT_EQ(j.str(), R"({"range_m": 1.235, "ticks": 42, "ok": true, "list": [1, "two", {}], "none": null})");
}

TEST(Json, StringsAreEscapedAndNonFiniteNumbersAreNull) {
  JsonWriter j;
  j.begin_object().field("text", "a \"quote\"\\\n\x01").field("nan", std::nan("")).field("inf", INFINITY);
  j.end_object();
  EXPECT_EQ(j.str(), R"({"text": "a \"quote\"\\\n\u0001", "nan": null, "inf": null})");
}

TEST(Json, IndentedOutput) {
  JsonWriter j(6, 2);
  j.begin_object().field("a", 1).key("b").begin_array().value(2).end_array().end_object();
  EXPECT_EQ(j.str(), "{\n  \"a\": 1,\n  \"b\": [\n    2\n  ]\n}");
}

}  // namespace
}  // namespace followd
