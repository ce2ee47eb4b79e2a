// A ChArUco board as the command line names it, "charuco:COLSxROWS:SQUARE_M:MARKER_M:DICT"
// (charuco:7x5:0.04:0.03:DICT_5X5_100: 7 x 5 squares of 4 cm, markers of 3 cm from the 5x5
// dictionary of 100), and the OpenCV 4.6 board it stands for. The board's object frame is
// OpenCV's: origin at the board's outer corner that its drawn image has at the top left, x along
// the columns, y along the rows (down in the drawn image), z into the board (away from a viewer
// of its printed face); chessboard corner k sits at ((k % (COLS-1)) + 1, (k / (COLS-1)) + 1)
// squares.
#pragma once

#include "core/result.h"

#include <opencv2/aruco/charuco.hpp>
#include <opencv2/core.hpp>

#include <string>

namespace gw::calibration {

struct BoardSpec {
  int columns = 0, rows = 0;  // squares
  double squareM = 0, markerM = 0;
  std::string dictionary;  // "DICT_5X5_100"
  int dictionaryId = 0;    // cv::aruco::PREDEFINED_DICTIONARY_NAME

  double widthM() const { return columns * squareM; }
  double heightM() const { return rows * squareM; }
  int cornerCount() const { return (columns - 1) * (rows - 1); }
};

// Parses the spec; an error says which part is wrong and what was expected.
Result<BoardSpec> parseBoardSpec(const std::string& text);
std::string boardSpecText(const BoardSpec& spec);

cv::Ptr<cv::aruco::CharucoBoard> makeBoard(const BoardSpec& spec);

// The board as printed: CV_8U, `pixelsPerSquare` per square, no margin, pixel (i, j) covering
// the object square [i, i+1] x [j, j+1] * squareM / pixelsPerSquare.
cv::Mat boardImage(const BoardSpec& spec, int pixelsPerSquare);

}  // namespace gw::calibration
