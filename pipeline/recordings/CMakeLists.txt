# recordings: ROS 1 bags (through Debian's rosbag_storage, with the sensor_msgs and tf2_msgs
# types and roscpp_serialization) and ROS 2 MCAP files (read here after the MCAP specification,
# over libzstd and liblz4, CDR decoded here) played as frames. A recorded message becomes a
# frame through the transport stage's ROS message codecs, as a live rosbridge one does; no
# WebSocket client and no rosbridge client is linked. No Qt of its own.
#
# Debian 12's ROS 1 packages ship no usable CMake or pkg-config files (rosbag_storage.pc names a
# pluginlib.pc that does not exist; the CMake configs need catkin), so the libraries are found by
# name. rosbag/bag.h includes ROS 2's pluginlib, class_loader, rcpputils, rcutils and
# ament_index_cpp headers, each installed in a folder of its own under /usr/include.
set(_gw_ros_libs "")
foreach(_lib roscpp_serialization rostime cpp_common console_bridge)
  find_library(GW_ROS_${_lib} NAMES ${_lib} REQUIRED)
  list(APPEND _gw_ros_libs ${GW_ROS_${_lib}})
endforeach()
set(_gw_ros_includes "")
foreach(_header pluginlib/class_loader.hpp class_loader/multi_library_class_loader.hpp
                rcpputils/shared_library.hpp rcutils/types.h ament_index_cpp/get_resource.hpp)
  string(REGEX REPLACE "/.*" "" _pkg "${_header}")
  find_path(GW_ROS_INCLUDE_${_pkg} NAMES ${_header} PATH_SUFFIXES ${_pkg} REQUIRED)
  list(APPEND _gw_ros_includes ${GW_ROS_INCLUDE_${_pkg}})
endforeach()
find_path(GW_SENSOR_MSGS_INCLUDE NAMES sensor_msgs/Image.h REQUIRED)
find_path(GW_TF2_MSGS_INCLUDE NAMES tf2_msgs/TFMessage.h REQUIRED)
find_library(GW_ZSTD NAMES zstd REQUIRED)
find_library(GW_LZ4 NAMES lz4 REQUIRED)
find_package(ZLIB REQUIRED)

gw_add_stage(recordings
  USES core sensors transport
  SOURCES bag_reader.cpp mcap_reader.cpp message_codecs.cpp recording.cpp recording_format.cpp
          recording_source.cpp
  LINKS ${_gw_ros_libs} ${GW_ZSTD} ${GW_LZ4} ZLIB::ZLIB Eigen3::Eigen)
target_include_directories(gw_recordings SYSTEM PRIVATE ${_gw_ros_includes}
                           ${GW_SENSOR_MSGS_INCLUDE} ${GW_TF2_MSGS_INCLUDE})
# rosbag_storage (with class_loader, rospack, Boost and libpython3.11 under it) is loaded by the
# first bag opened, from this module (bag_module.h, core/modules.h): the stage links only the
# message serialization the codecs use.
find_library(GW_ROS_rosbag_storage NAMES rosbag_storage REQUIRED)
add_library(gw_rosbag MODULE bag_module.cpp)
target_include_directories(gw_rosbag PRIVATE ${PROJECT_SOURCE_DIR}/pipeline)
target_include_directories(gw_rosbag SYSTEM PRIVATE ${_gw_ros_includes})
target_link_libraries(gw_rosbag PRIVATE ${GW_ROS_rosbag_storage} ${_gw_ros_libs})
target_link_options(gw_rosbag PRIVATE -Wl,--as-needed -Wl,-O1)
add_dependencies(gw_recordings gw_rosbag)
set_source_files_properties(bag_reader.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON
                            COMPILE_DEFINITIONS "GW_ROSBAG_MODULE=\"$<TARGET_FILE:gw_rosbag>\"")
