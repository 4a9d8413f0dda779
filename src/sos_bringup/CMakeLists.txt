cmake_minimum_required(VERSION 3.10)
project(sos_bringup)

find_package(catkin REQUIRED)
catkin_package()

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  find_package(roslaunch REQUIRED)
  # Every whole-stack test in test/ (the workspace's top-level test folder) runs in CI.
  file(GLOB WHOLE_STACK_TESTS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} test/*.test)
  # mission_sim.test (one whole mission through search.launch, about 3 min) is among them.
  # So is agreement.test: the ROS stack in strict lockstep against ./sos demo on one trial (~6 min).
  foreach(t ${WHOLE_STACK_TESTS})
    add_rostest(${t})
  endforeach()
  # Launch files must resolve (args, includes, packages) without starting anything.
  roslaunch_add_file_check(launch USE_TEST_DEPENDENCIES)
endif()

install(DIRECTORY launch rviz DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
# the env-loader of the machine for the heavy nodes (search.launch heavy_address:=...)
install(DIRECTORY env DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION} USE_SOURCE_PERMISSIONS)
# config/ is a link to the workspace's catkin_ws_config/ (robot.yaml, kinect.yaml): install the
# files it points to, not the link, which would dangle in the install space.
file(GLOB SOS_BRINGUP_CONFIG_FILES RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} config/*.yaml)
install(FILES ${SOS_BRINGUP_CONFIG_FILES} DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}/config)
install(DIRECTORY urdf DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION} OPTIONAL)
