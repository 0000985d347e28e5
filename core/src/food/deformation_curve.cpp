#include "pickcell/core/food/deformation_curve.hpp"

#include <cmath>
#include <string>

#include "pickcell/core/errors.hpp"
#include "pickcell/core/food/product_finder.hpp"

namespace pickcell::food {

FoodDimension food_dimension_from_name(FoodProduct product, std::string_view name) {
  switch (product) {
    case FoodProduct::kBurger:
      if (name == "major") return FoodDimension::kLength;
      if (name == "minor") return FoodDimension::kWidth;
      throw InvalidInput("a burger varies its \"major\" or \"minor\" axis", "/vary");
    case FoodProduct::kTrapezoid:
      if (name == "h") return FoodDimension::kLength;
      if (name == "b") return FoodDimension::kWidth;
      if (name == "b1") return FoodDimension::kNarrow;
      throw InvalidInput("a trapezoid varies \"h\", \"b\" or \"b1\"", "/vary");
    case FoodProduct::kFillet:
    case FoodProduct::kChickenBreast:
      if (name == "length") return FoodDimension::kLength;
      if (name == "width") return FoodDimension::kWidth;
      throw InvalidInput(std::string(to_string(product)) + " varies its \"length\" or \"width\"",
                         "/vary");
  }
  throw InvalidInput("unknown product", "/product");
}

std::vector<DeformationPoint> deformation_curve(FoodProduct product, FoodDimension dimension,
                                                double from, double to, int steps) {
  if (!(from >= -0.5 && from <= 0.5 && to >= -0.5 && to <= 0.5))
    throw InvalidInput("deviations must be -0.5 to 0.5 (relative)", "/from");
  if (!(to > from)) throw InvalidInput("--to must be above --from", "/to");
  if (steps < 2 || steps > 1001) throw InvalidInput("steps must be 2 to 1001", "/steps");
  if (dimension == FoodDimension::kNarrow && product != FoodProduct::kTrapezoid)
    throw InvalidInput("only a trapezoid has a narrow side", "/vary");
  const ProductGrasp grasp = standard_grasp(product);
  const ThreeFingerGripper gripper = standard_gripper(grasp);
  const ProductMechanics mechanics = standard_mechanics(product);
  std::vector<DeformationPoint> curve;
  for (int i = 0; i < steps; ++i) {
    DeformationPoint point;
    // From the ends inwards, so that 0 comes out as 0 and not as 1e-17.
    point.deviation = i * 2 < steps ? from + (to - from) * i / (steps - 1)
                                    : to - (to - from) * (steps - 1 - i) / (steps - 1);
    FoodDims dims = standard_dims(product);
    double& varied = dimension == FoodDimension::kLength  ? dims.length_m
                     : dimension == FoodDimension::kWidth ? dims.width_m
                                                          : dims.narrow_m;
    varied *= 1.0 + point.deviation;
    const Polygon2 outline = product_outline(product, dims, 720);
    const PlanarVector inertia = inertia_vector(outline);
    point.grasp = simulate_grasp(outline, online_grasp(inertia, grasp, 1.0), gripper, mechanics);
    const Vec2 along = inertia.direction();
    point.force_product_n = {point.grasp.force_n.dot(along),
                             point.grasp.force_n.dot(Vec2(-along.y(), along.x()))};
    curve.push_back(std::move(point));
  }
  return curve;
}

}  // namespace pickcell::food
