# pickcell_core: pure logic. Links only Eigen, OpenCV and PCL; no sockets, files or threads.
add_library(pickcell_core
  src/cup_contact.cpp
  src/flat_grasp.cpp
  src/geometry.cpp
  src/grasp_plan.cpp
  src/gripper.cpp
  src/pca_frame.cpp
  src/pcl_edge_model.cpp
  src/plan_svg.cpp
  src/planner.cpp
  src/point_cloud.cpp
  src/raster_edge_model.cpp
  src/recipe.cpp
  src/regret.cpp
  src/rolling_lift.cpp
)
target_include_directories(pickcell_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(pickcell_core SYSTEM PRIVATE ${PCL_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
target_link_libraries(pickcell_core
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE pickcell_warnings ${OpenCV_LIBS} ${PCL_COMMON_LIBRARIES} ${PCL_SURFACE_LIBRARIES})
