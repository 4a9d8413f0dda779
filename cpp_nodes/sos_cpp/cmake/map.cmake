# Map part of sos_cpp (issue 7): ROS-free OctoMap core `sos_map`, its command-line tool and the
# thin roscpp node `octomap_mapper`. Included at the end of the package CMakeLists.txt, after
# catkin_package(); needs find_package(octomap) and the catkin components roscpp sensor_msgs
# nav_msgs visualization_msgs std_srvs tf2 tf2_ros geometry_msgs sos_msgs.
find_package(octomap REQUIRED)

set(SOS_MAP_DIR ${CMAKE_CURRENT_LIST_DIR}/..)
file(GLOB SOS_MAP_SOURCES ${SOS_MAP_DIR}/src/map/*.cpp)

add_library(sos_map ${SOS_MAP_SOURCES})
target_include_directories(sos_map PUBLIC ${SOS_MAP_DIR}/include)
# octo_map.h forward-declares the OcTree, so users of sos_map need no OctoMap headers.
target_include_directories(sos_map SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(sos_map ${OCTOMAP_LIBRARIES})
set_target_properties(sos_map PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_executable(octomap_mapper_tool ${SOS_MAP_DIR}/nodes/octomap_mapper_tool.cpp)
target_link_libraries(octomap_mapper_tool sos_map sos_params)

# nav_msgs and std_srvs are catkin components of the package (PKG_DEPS in CMakeLists.txt).
add_library(sos_octomap_mapper_node ${SOS_MAP_DIR}/nodes/octomap_mapper_node.cpp)
set(SOS_MAP_NODE_INCLUDES ${catkin_INCLUDE_DIRS})
target_include_directories(sos_octomap_mapper_node SYSTEM PRIVATE ${SOS_MAP_NODE_INCLUDES})
target_link_libraries(sos_octomap_mapper_node sos_map sos_diagnostics ${catkin_LIBRARIES})
add_dependencies(sos_octomap_mapper_node ${catkin_EXPORTED_TARGETS})
add_executable(octomap_mapper ${SOS_MAP_DIR}/nodes/octomap_mapper.cpp)
target_include_directories(octomap_mapper SYSTEM PRIVATE ${SOS_MAP_NODE_INCLUDES})
target_link_libraries(octomap_mapper sos_octomap_mapper_node)

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_sos_map ${SOS_MAP_DIR}/test/map/test_octo_map.cpp
    ${SOS_MAP_DIR}/test/map/test_mapper.cpp)
  if(TARGET test_sos_map)
    target_link_libraries(test_sos_map sos_map sos_params)
    target_compile_definitions(test_sos_map PRIVATE SOS_CONFIG_DIR="${SOS_MAP_DIR}/config")
  endif()
endif()

install(TARGETS octomap_mapper octomap_mapper_tool sos_map sos_octomap_mapper_node
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
