# calibration: the camera-to-robot-base transform from what the camera sees. A ChArUco board
# (OpenCV's aruco module) at a known pose in the base frame, hand-eye calibration from pairs of
# arm poses and board views (cv::calibrateHandEye), and a quick "table frame" guess on the
# support plane under the camera. No Qt.
gw_add_stage(calibration
  USES core sensors preprocess
  SOURCES charuco_board.cpp board_pose.cpp hand_eye.cpp table_frame.cpp calibration_json.cpp
          rebased_source.cpp
  LINKS opencv_core opencv_imgproc opencv_calib3d
        opencv_aruco Eigen3::Eigen nlohmann_json::nlohmann_json)
