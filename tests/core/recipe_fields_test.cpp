// The recipe fields the classifier reads: the product density, and the seal
// level under its current and its older name.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "pickcell/core/errors.hpp"
#include "pickcell/core/recipe.hpp"

namespace pickcell {
namespace {

using json = nlohmann::json;

TEST(RecipeFields, DensityRoundTripsAndIsRangeChecked) {
  const Recipe r = recipe_from_json(json::parse(R"({"piece": {"density_kg_per_m3": 980}})"));
  EXPECT_DOUBLE_EQ(r.piece.density_kg_per_m3, 980.0);
  EXPECT_DOUBLE_EQ(recipe_to_json(r)["piece"]["density_kg_per_m3"].get<double>(), 980.0);
  EXPECT_DOUBLE_EQ(Recipe{}.piece.density_kg_per_m3, 1040.0);
  for (const char* bad :
       {R"({"piece": {"density_kg_per_m3": 20}})", R"({"piece": {"density_kg_per_m3": 9000}})",
        R"({"piece": {"density_kg_per_m3": "heavy"}})"}) {
    try {
      recipe_from_json(json::parse(bad));
      FAIL() << bad;
    } catch (const InvalidInput& e) {
      EXPECT_EQ(e.field(), "/piece/density_kg_per_m3") << bad;
    }
  }
  try {
    recipe_from_json(json::parse(R"({"piece": {"density_kg_per_m3": 20}})"));
  } catch (const InvalidInput& e) {
    EXPECT_STREQ(e.what(),
                 "piece/density_kg_per_m3 = 20 kg/m3 is out of range; allowed 300 to 2500 kg/m3");
  }
}

TEST(RecipeFields, TheSealLevelReadsItsOlderNameAndRefusesBoth) {
  const Recipe old = recipe_from_json(
      json::parse(R"({"signals": {"hold_pa": 7000, "hold_hysteresis_pa": 1500}})"));
  EXPECT_DOUBLE_EQ(old.signals.seal_pa, 7000.0);
  EXPECT_DOUBLE_EQ(old.signals.seal_hysteresis_pa, 1500.0);
  const json written = recipe_to_json(old);
  EXPECT_FALSE(written["signals"].contains("hold_pa"));
  EXPECT_DOUBLE_EQ(written["signals"]["seal_pa"].get<double>(), 7000.0);
  EXPECT_DOUBLE_EQ(recipe_from_json(written).signals.seal_pa, 7000.0);
  try {
    recipe_from_json(json::parse(R"({"signals": {"hold_pa": 7000, "seal_pa": 6000}})"));
    FAIL() << "both names accepted";
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.field(), "/signals/hold_pa");
  }
  try {  // the old name is range-checked like the new one
    recipe_from_json(json::parse(R"({"signals": {"hold_pa": 1}})"));
    FAIL() << "out of range accepted";
  } catch (const InvalidInput& e) {
    EXPECT_EQ(e.field(), "/signals/seal_pa");
  }
}

}  // namespace
}  // namespace pickcell
