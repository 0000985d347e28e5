#pragma once
// Constants the food tests share.

#include <cmath>

#include "pickcell/core/food/food_product.hpp"

namespace pickcell::test {

inline constexpr double kDeg = M_PI / 180.0;

/// Every product the food cell knows.
inline constexpr food::FoodProduct kFoodProducts[] = {
    food::FoodProduct::kBurger, food::FoodProduct::kTrapezoid, food::FoodProduct::kFillet,
    food::FoodProduct::kChickenBreast};

}  // namespace pickcell::test
