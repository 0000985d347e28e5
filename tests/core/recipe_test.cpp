#include "pickcell/core/recipe.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "pickcell/core/errors.hpp"

namespace pickcell {
namespace {

using json = nlohmann::json;
using ::testing::AllOf;
using ::testing::HasSubstr;

/// The InvalidInput a JSON recipe raises: field pointer and message.
std::pair<std::string, std::string> rejection(const json& j) {
  try {
    recipe_from_json(j);
  } catch (const InvalidInput& e) {
    return {e.field(), e.what()};
  }
  return {"", "accepted"};
}

TEST(Recipe, DefaultsArePaperValues) {
  const Recipe r;
  EXPECT_NO_THROW(validate(r));
  EXPECT_DOUBLE_EQ(r.gripper.spacing_m, 0.150);
  EXPECT_DOUBLE_EQ(r.gripper.piston.pressure_pa, 1.15e5);
  EXPECT_DOUBLE_EQ(r.contact.press_depth_m, 0.040);
  EXPECT_DOUBLE_EQ(r.rolling.margin_m, 0.020);
  EXPECT_DOUBLE_EQ(r.rolling.lift_height_m, 0.150);
  EXPECT_NEAR(r.rolling.via_tilt_rad * 180.0 / M_PI, 25.0, 1e-12);
}

TEST(Recipe, JsonRoundTripKeepsEveryField) {
  Recipe r;
  r.name = "loin-flat";
  r.product = ProductKind::kLoin;
  r.strategy = Strategy::kFlat;
  r.gripper.spacing_m = 0.2;
  r.rolling.via_tilt_rad = 30.0 * M_PI / 180.0;
  r.place.position_m = Vec3(0.5, -0.4, 0.2);
  const json j = recipe_to_json(r);
  EXPECT_EQ(j["strategy"], "flat");
  EXPECT_DOUBLE_EQ(j["rolling"]["via_tilt_deg"].get<double>(), 30.0);
  EXPECT_EQ(j["place"]["position_m"].size(), 3u);
  const Recipe back = recipe_from_json(j);
  EXPECT_EQ(recipe_to_json(back), j);
}

TEST(Recipe, MissingFieldsKeepDefaults) {
  const Recipe r = recipe_from_json(json{{"name", "x"}, {"gripper", {{"spacing_m", 0.18}}}});
  EXPECT_DOUBLE_EQ(r.gripper.spacing_m, 0.18);
  EXPECT_DOUBLE_EQ(r.gripper.piston.pressure_pa, 1.15e5);
}

TEST(Recipe, OutOfRangeNamesFieldValueAndRange) {
  const auto [field, message] = rejection(json{{"gripper", {{"piston_pressure_pa", 9.0e5}}}});
  EXPECT_EQ(field, "/gripper/piston_pressure_pa");
  EXPECT_THAT(message, AllOf(HasSubstr("gripper/piston_pressure_pa"), HasSubstr("900000"),
                             HasSubstr("0 to 600000 Pa")));
  const auto [tilt_field, tilt_message] = rejection(json{{"rolling", {{"via_tilt_deg", -5}}}});
  EXPECT_EQ(tilt_field, "/rolling/via_tilt_deg");
  EXPECT_THAT(tilt_message, HasSubstr("0 to 60 deg"));
  EXPECT_EQ(rejection(json{{"place", {{"position_m", {0.1, 0.2, 7.0}}}}}).first,
            "/place/position_m/2");
}

TEST(Recipe, RejectsUnknownFieldsWrongTypesAndBadNames) {
  EXPECT_EQ(rejection(json{{"gripper", {{"spacing", 0.15}}}}).first, "/gripper/spacing");
  EXPECT_EQ(rejection(json{{"gripper", {{"spacing_m", "wide"}}}}).first, "/gripper/spacing_m");
  EXPECT_EQ(rejection(json{{"strategy", "sideways"}}).first, "/strategy");
  EXPECT_THAT(rejection(json{{"strategy", "sideways"}}).second, HasSubstr("flat, rolling"));
  EXPECT_EQ(rejection(json{{"product", "chicken"}}).first, "/product");
  EXPECT_EQ(rejection(json{{"name", "bad name!"}}).first, "/name");
  EXPECT_EQ(rejection(json{{"name", ""}}).first, "/name");
  EXPECT_EQ(rejection(json::array()).second.find("JSON object") != std::string::npos, true);
}

TEST(Recipe, CrossFieldRules) {
  // 100 mm spacing with 110 mm cups along the rod: the cups would overlap.
  const auto [field, message] = rejection(json{{"gripper", {{"spacing_m", 0.10}}}});
  EXPECT_EQ(field, "/gripper/spacing_m");
  EXPECT_THAT(message, HasSubstr("overlap"));
  EXPECT_EQ(
      rejection(json{{"gripper", {{"cup_minor_axis_m", 0.2}, {"cup_major_axis_m", 0.15}}}}).first,
      "/gripper/cup_minor_axis_m");
  EXPECT_EQ(
      rejection(json{{"rolling", {{"optimizer_step_m", 0.001}, {"optimizer_tolerance_m", 0.005}}}})
          .first,
      "/rolling/optimizer_tolerance_m");
}

TEST(Recipe, ValidateCatchesInMemoryEdits) {
  Recipe r;
  r.contact.press_depth_m = 0.5;
  try {
    validate(r);
    FAIL() << "accepted a 500 mm press depth";
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.field(), "/contact/press_depth_m");
  }
}

}  // namespace
}  // namespace pickcell
