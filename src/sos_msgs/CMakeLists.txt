cmake_minimum_required(VERSION 3.10)
project(sos_msgs)

set(MSG_DEPS std_msgs geometry_msgs sensor_msgs nav_msgs actionlib_msgs)
find_package(catkin REQUIRED COMPONENTS message_generation ${MSG_DEPS})

file(GLOB MSG_FILES RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/msg msg/*.msg)
file(GLOB SRV_FILES RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/srv srv/*.srv)
add_message_files(FILES ${MSG_FILES})
add_service_files(FILES ${SRV_FILES})
add_action_files(FILES FindObjects.action)
generate_messages(DEPENDENCIES ${MSG_DEPS})

catkin_package(CATKIN_DEPENDS message_runtime ${MSG_DEPS})
