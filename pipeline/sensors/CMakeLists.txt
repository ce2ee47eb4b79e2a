# sensors: every file format Groundwork reads frames from (organized PCD, RGB-D pairs and
# sequences, LiDAR scans with KITTI or explicit calibration, scene files), behind one FrameSource,
# the FrameFormat registry every input format is opened through, and the one image decoder.
gw_add_stage(sensors
  USES core projection
  SOURCES cloud_blob.cpp pcd_reader.cpp ply_reader.cpp intrinsics_io.cpp pcd_input.cpp rgbd_input.cpp lidar_input.cpp
          trajectory.cpp frame_source.cpp scene_description.cpp image_decode.cpp
          frame_format.cpp file_formats.cpp camera_to_base_file.cpp pcd_writer.cpp fused_input.cpp
  LINKS pcl_common opencv_core
        Eigen3::Eigen nlohmann_json::nlohmann_json yaml-cpp)
