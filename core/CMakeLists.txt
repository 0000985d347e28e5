# pickcell_core: pure logic. Links only Eigen, OpenCV and PCL; no sockets, files or threads.
add_library(pickcell_core
  src/meat/piece_mass.cpp
  src/meat/trace_analytics.cpp
  src/meat/trial_classifier.cpp
  src/meat/cup_contact.cpp
  src/utc_time.cpp
  src/plant/oee.cpp
  src/plant/pack_tags.cpp
  src/plant/utc_instant.cpp
  src/vector_code.cpp
  src/cycle/cycle_runner.cpp
  src/cycle/trial_end_rule.cpp
  src/cycle/packml_state.cpp
  src/meat/pick_cycle.cpp
  src/meat/regrasp_policy.cpp
  src/cycle/trial_record.cpp
  src/ports/command_level.cpp
  src/ports/lifecycle.cpp
  src/food/belt_calibration.cpp
  src/food/command_link.cpp
  src/food/adaptive_grasp.cpp
  src/food/food_cell_params.cpp
  src/food/pick_pipeline.cpp
  src/food/scara_motion.cpp
  src/food/deformation_curve.cpp
  src/food/food_product.cpp
  src/food/food_recipes.cpp
  src/food/grasp_deformation.cpp
  src/food/grasp_vector.cpp
  src/food/belt_light.cpp
  src/food/grey_threshold.cpp
  src/food/inertia_vector.cpp
  src/food/product_blobs.cpp
  src/food/product_finder.cpp
  src/food/product_split.cpp
  src/pcb/belt_tracker.cpp
  src/pcb/chamber_direction.cpp
  src/pcb/grasp_point.cpp
  src/pcb/pcb_pick_cycle.cpp
  src/pcb/regrasp_sequencer.cpp
  src/pcb/smart_cup_classifier.cpp
  src/pcb/smart_cup_params.cpp
  src/cell_kind.cpp
  src/meat/flat_grasp.cpp
  src/json_input.cpp
  src/geometry.cpp
  src/meat/grasp_plan.cpp
  src/meat/gripper.cpp
  src/pca_frame.cpp
  src/meat/pcl_edge_model.cpp
  src/meat/plan_svg.cpp
  src/meat/planner.cpp
  src/point_cloud.cpp
  src/meat/raster_edge_model.cpp
  src/recipe.cpp
  src/recipe_library.cpp
  src/meat/regret.cpp
  src/meat/rolling_lift.cpp
  src/text_input.cpp
  src/trial_outcome.cpp
)
target_include_directories(pickcell_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# The private headers of src/ (plan frames, vector dispatch) serve src/meat/ too.
target_include_directories(pickcell_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# OpenCV is public: the camera port hands out cv::Mat images.
target_include_directories(pickcell_core SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_include_directories(pickcell_core SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(pickcell_core
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_calib3d
  PRIVATE pickcell_warnings ${PCL_COMMON_LIBRARIES} ${PCL_SURFACE_LIBRARIES} ${PCL_SEARCH_LIBRARIES}
          ${PCL_KDTREE_LIBRARIES})
# `#pragma omp simd` in the per-point loops (see src/vector_dispatch.hpp); no OpenMP runtime.
target_compile_options(pickcell_core PRIVATE -fopenmp-simd)
