cmake_minimum_required(VERSION 3.10)
project(sos_cpp)

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra)

# One dependency list, reused by find_package and catkin_package.
# nav_msgs and std_srvs are used by the map part (cmake/map.cmake).
# roslib: the tools find the package's config the ROS way (ros::package::getPath).
# diagnostic_msgs: every node's health on /diagnostics (sos_diagnostics).
set(PKG_DEPS roscpp roslib sensor_msgs geometry_msgs visualization_msgs nav_msgs std_srvs
  pcl_conversions tf2_ros tf2_eigen sos_msgs diagnostic_msgs)
find_package(catkin REQUIRED COMPONENTS ${PKG_DEPS})
find_package(PCL REQUIRED COMPONENTS common io filters kdtree search sample_consensus
  segmentation features keypoints registration)
find_package(OpenCV REQUIRED COMPONENTS core ml)
find_package(OpenMP REQUIRED)
find_package(Eigen3 REQUIRED)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES sos_near sos_near_ros sos_params sos_diagnostics
  CATKIN_DEPENDS ${PKG_DEPS}
  DEPENDS PCL
)

include_directories(include ${catkin_INCLUDE_DIRS} ${PCL_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS}
  ${EIGEN3_INCLUDE_DIR})
# PCL's definitions hold flags for its own build on some platforms; keep only -D ones.
foreach(def ${PCL_DEFINITIONS})
  if(def MATCHES "^-D")
    add_definitions(${def})
  endif()
endforeach()

# --- near: the ROS-free recognition library (002 III-C-1, 001 III-E) ------------------------
# Few translation units: PCL templates compile slowly.
add_library(sos_near
  src/near/cloud.cpp
  src/near/segmentation.cpp
  src/near/features.cpp
  src/near/bow.cpp
  src/near/registration.cpp
  src/near/dataset.cpp
  src/near/recognizer.cpp
  src/near/pipeline.cpp
)
target_link_libraries(sos_near ${PCL_LIBRARIES} ${OpenCV_LIBS} OpenMP::OpenMP_CXX)
# GCC 12 reports a false -Warray-bounds inside Eigen's umeyama (instantiated by PCL's ICP).
set_source_files_properties(src/near/registration.cpp PROPERTIES COMPILE_OPTIONS -Wno-array-bounds)

# Parameters from the config YAML files for the ROS-free tools (the nodes read the same files
# from the parameter server).
add_library(sos_params src/common/yaml_params.cpp)
target_link_libraries(sos_params ${OpenCV_LIBS} ${catkin_LIBRARIES})

# Every node's health on /diagnostics: the ROS-free rules (health.cpp) and their publisher.
add_library(sos_diagnostics src/common/health.cpp src/common/diagnostics.cpp)
target_link_libraries(sos_diagnostics ${catkin_LIBRARIES})
add_dependencies(sos_diagnostics ${catkin_EXPORTED_TARGETS})
set_target_properties(sos_diagnostics PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The node class lives in a library so that the node, tests and a nodelet could share it.
add_library(sos_near_ros src/near_recognizer_node.cpp)
target_link_libraries(sos_near_ros sos_near sos_diagnostics ${catkin_LIBRARIES})
add_dependencies(sos_near_ros ${catkin_EXPORTED_TARGETS})

add_executable(near_recognizer nodes/near_recognizer.cpp)
target_link_libraries(near_recognizer sos_near_ros)
add_dependencies(near_recognizer ${catkin_EXPORTED_TARGETS})

# Command-line tools (ROS-free): ./sos clusters, ./sos train near, ./sos bench recognition,
# and sos_near_classify (the mission's near recognition in simulation, sos_py mission/nearport.py).
foreach(tool sos_clusters sos_near_train sos_near_bench sos_near_classify)
  add_executable(${tool} tools/${tool}.cpp)
  target_link_libraries(${tool} sos_near)
endforeach()
target_link_libraries(sos_near_classify sos_params)

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_near test/test_near.cpp)
  # Real PCL test frames live beside the repository (../shared/data); tests skip without them.
  get_filename_component(SOS_SHARED_DATA "${CMAKE_CURRENT_SOURCE_DIR}/../../../shared/data" REALPATH)
  if(TARGET test_near)
    target_link_libraries(test_near sos_near)
    target_compile_definitions(test_near PRIVATE
      SOS_SHARED_DATA="${SOS_SHARED_DATA}")
  endif()
  # NearPipeline, its parameters and the node's checks: the tiny committed model, no roscore.
  catkin_add_gtest(test_near_pipeline test/test_near_pipeline.cpp)
  if(TARGET test_near_pipeline)
    target_link_libraries(test_near_pipeline sos_near_ros sos_params)
    target_compile_definitions(test_near_pipeline PRIVATE
      SOS_SHARED_DATA="${SOS_SHARED_DATA}"
      SOS_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/test/data"
      SOS_CONFIG_DIR="${CMAKE_CURRENT_SOURCE_DIR}/config")
  endif()
  # The level rules of sos_diagnostics (the same cases as sos_py's test_common_health.py).
  catkin_add_gtest(test_health test/test_health.cpp)
  if(TARGET test_health)
    target_link_libraries(test_health sos_diagnostics)
  endif()
  find_package(rostest REQUIRED)
  add_rostest(test/near_recognizer.test DEPENDENCIES near_recognizer)
endif()

install(TARGETS sos_near sos_near_ros sos_params sos_diagnostics
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
install(TARGETS near_recognizer sos_clusters sos_near_train sos_near_bench sos_near_classify
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/sos_cpp/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY launch config DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(DIRECTORY models DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION} OPTIONAL)

# The OctoMap library and node (map part of the package) are added by this file.
include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/map.cmake OPTIONAL)
