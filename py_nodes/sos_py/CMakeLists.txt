cmake_minimum_required(VERSION 3.10)
project(sos_py)

set(PKG_DEPS rospy std_msgs std_srvs sensor_msgs geometry_msgs nav_msgs visualization_msgs
  actionlib actionlib_msgs move_base_msgs rosgraph_msgs tf2_ros sos_msgs)
find_package(catkin REQUIRED COMPONENTS ${PKG_DEPS})

catkin_python_setup()

# Sourcing devel/setup.bash puts the workspace's .venv first on PATH, so nodes whose shebang
# is `#!/usr/bin/env python3` run under the interpreter that has PyBullet and PyMaxflow.
get_filename_component(SOS_ROOT "${CMAKE_SOURCE_DIR}/.." REALPATH)
catkin_add_env_hooks(50.sos_venv SHELLS sh DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/env-hooks)

catkin_package(CATKIN_DEPENDS ${PKG_DEPS})

catkin_install_python(PROGRAMS
  nodes/executive
  nodes/far_guess
  nodes/floor_segmenter
  nodes/navigator
  nodes/pixel_to_ground
  nodes/planner
  nodes/simulator
  nodes/viewpoint_planner
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  # Node-level tests (tier 2); the core's pytest suite (tier 1) is run by ./sos test.
  file(GLOB NODE_TESTS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} test/*.test)
  foreach(t ${NODE_TESTS})
    add_rostest(${t})
  endforeach()
endif()

install(DIRECTORY config DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(DIRECTORY models DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION} OPTIONAL)
