# pickcell_drivers: adapters behind core's ports (sim/, file/, and one folder per real
# device family, e.g. smart_cup_serial/).
# Links core; never server or db.
# The real devices' adapters read on threads of their own (a serial link blocks).
find_package(Threads REQUIRED)
# Smart ejectors behind an IO-Link master speak Modbus TCP (Debian libmodbus-dev).
find_package(PkgConfig REQUIRED)
pkg_check_modules(MODBUS REQUIRED IMPORTED_TARGET GLOBAL libmodbus)
# GenICam cameras (GigE Vision, USB3 Vision) through Aravis (Debian libaravis-dev).
pkg_check_modules(ARAVIS REQUIRED IMPORTED_TARGET GLOBAL aravis-0.8)
add_library(pickcell_drivers
  src/device_settings.cpp
  src/file/cloud_file.cpp
  src/file/grey_image_file.cpp
  src/file/pcd_header.cpp
  src/file/ply_header.cpp
  src/folder_camera/folder_cloud_camera.cpp
  src/folder_camera/top_piece.cpp
  src/genicam/genicam_color_camera.cpp
  src/genicam/pixel_conversion.cpp
  src/iolink_modbus/iolink_vacuum.cpp
  src/iolink_modbus/scpsi_process_data.cpp
  src/modbus_encoder/modbus_encoder_conveyor.cpp
  src/smart_cup_serial/pressure_line.cpp
  src/smart_cup_serial/serial_chamber_sensor.cpp
  src/smart_cup_serial/serial_port.cpp
  src/ur/control_script.cpp
  src/ur/dashboard_client.cpp
  src/ur/rtde_client.cpp
  src/ur/rtde_protocol.cpp
  src/ur/script_sender.cpp
  src/ur/tcp_link.cpp
  src/ur/ur_io_vacuum.cpp
  src/ur/ur_robot_arm.cpp
  src/sim/meat/box_stack.cpp
  src/sim/meat/camera_render.cpp
  src/sim/meat/cup_seal.cpp
  src/sim/meat/cup_strength.cpp
  src/sim/meat/ejector.cpp
  src/sim/meat/lift_loads.cpp
  src/sim/meat/referee.cpp
  src/sim/meat/rim_contact.cpp
  src/sim/meat/transfer_loads.cpp
  src/sim/food/food_batch.cpp
  src/sim/food/food_image.cpp
  src/sim/food/food_item.cpp
  src/sim/food/food_scene.cpp
  src/sim/food/grasp_transition.cpp
  src/sim/pcb/belt_drag.cpp
  src/sim/pcb/chamber_seal.cpp
  src/sim/pcb/pcb_board.cpp
  src/sim/pcb/pcb_trials.cpp
  src/sim/pcb/pcb_world.cpp
  src/sim/pcb/sim_pcb_devices.cpp
  src/sim/meat/product_physics.cpp
  src/sim/meat/sim_cell.cpp
  src/sim/sim_pacer.cpp
  src/sim/meat/sim_world.cpp
  src/sim/meat/synthetic_cloud.cpp
)
target_include_directories(pickcell_drivers PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(pickcell_drivers SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(pickcell_drivers
  PUBLIC pickcell_core
  PRIVATE pickcell_warnings Threads::Threads PkgConfig::MODBUS PkgConfig::ARAVIS opencv_imgcodecs ${PCL_COMMON_LIBRARIES} ${PCL_IO_LIBRARIES} ${PCL_SEGMENTATION_LIBRARIES}
          ${PCL_SEARCH_LIBRARIES} ${PCL_KDTREE_LIBRARIES})
