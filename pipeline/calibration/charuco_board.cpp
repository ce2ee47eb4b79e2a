#include "calibration/charuco_board.h"

#include "core/numbers.h"

#include <map>
#include <vector>

namespace gw::calibration {
namespace {

const std::map<std::string, int>& dictionaries() {
  using namespace cv::aruco;
  static const std::map<std::string, int> names{
      {"DICT_4X4_50", DICT_4X4_50},     {"DICT_4X4_100", DICT_4X4_100},   {"DICT_4X4_250", DICT_4X4_250},
      {"DICT_4X4_1000", DICT_4X4_1000}, {"DICT_5X5_50", DICT_5X5_50},     {"DICT_5X5_100", DICT_5X5_100},
      {"DICT_5X5_250", DICT_5X5_250},   {"DICT_5X5_1000", DICT_5X5_1000}, {"DICT_6X6_50", DICT_6X6_50},
      {"DICT_6X6_100", DICT_6X6_100},   {"DICT_6X6_250", DICT_6X6_250},   {"DICT_6X6_1000", DICT_6X6_1000},
      {"DICT_7X7_50", DICT_7X7_50},     {"DICT_7X7_100", DICT_7X7_100},   {"DICT_7X7_250", DICT_7X7_250},
      {"DICT_7X7_1000", DICT_7X7_1000}, {"DICT_ARUCO_ORIGINAL", DICT_ARUCO_ORIGINAL}};
  return names;
}

// The number of markers a dictionary holds, from its name's suffix.
int dictionarySize(const std::string& name) {
  if (name == "DICT_ARUCO_ORIGINAL") return 1024;
  const auto at = name.rfind('_');
  auto n = parseInteger(name.substr(at + 1));
  return n ? static_cast<int>(*n) : 0;
}

std::vector<std::string> split(const std::string& text, char by) {
  std::vector<std::string> parts;
  std::string::size_type from = 0;
  for (;;) {
    const auto at = text.find(by, from);
    parts.push_back(text.substr(from, at == std::string::npos ? std::string::npos : at - from));
    if (at == std::string::npos) return parts;
    from = at + 1;
  }
}

}  // namespace

Result<BoardSpec> parseBoardSpec(const std::string& text) {
  const std::string form = "expected charuco:COLSxROWS:SQUARE_M:MARKER_M:DICT (charuco:7x5:0.04:0.03:DICT_5X5_100)";
  const auto parts = split(text, ':');
  if (parts.size() != 5 || parts[0] != "charuco") return makeError("board '" + text + "': " + form);
  const auto size = split(parts[1], 'x');
  if (size.size() != 2) return makeError("board '" + text + "': '" + parts[1] + "' is not COLSxROWS; " + form);
  auto cols = parseInteger(size[0]);
  auto rows = parseInteger(size[1]);
  if (!cols || !rows || *cols < 3 || *rows < 3 || *cols > 64 || *rows > 64)
    return makeError("board '" + text + "': columns and rows must be whole numbers in [3, 64], not '" + parts[1] + "'");
  auto square = parseDouble(parts[2]);
  auto marker = parseDouble(parts[3]);
  if (!square || *square <= 0 || *square > 1)
    return makeError("board '" + text + "': the square size must be metres in (0, 1], not '" + parts[2] + "'");
  if (!marker || *marker <= 0 || *marker >= *square)
    return makeError("board '" + text + "': the marker size must be metres, above 0 and below the square's " +
                     parts[2] + ", not '" + parts[3] + "'");
  const auto dict = dictionaries().find(parts[4]);
  if (dict == dictionaries().end()) {
    std::string known;
    for (const auto& [name, id] : dictionaries()) known += (known.empty() ? "" : ", ") + name;
    return makeError("board '" + text + "': unknown dictionary '" + parts[4] + "' (known: " + known + ")");
  }
  BoardSpec spec;
  spec.columns = static_cast<int>(*cols);
  spec.rows = static_cast<int>(*rows);
  spec.squareM = *square;
  spec.markerM = *marker;
  spec.dictionary = dict->first;
  spec.dictionaryId = dict->second;
  const int markers = spec.columns * spec.rows / 2;
  if (markers > dictionarySize(spec.dictionary))
    return makeError("board '" + text + "': a " + parts[1] + " board has " + std::to_string(markers) +
                     " markers, more than " + spec.dictionary + " holds");
  return spec;
}

std::string boardSpecText(const BoardSpec& spec) {
  return "charuco:" + std::to_string(spec.columns) + "x" + std::to_string(spec.rows) + ":" +
         formatShortest(spec.squareM) + ":" + formatShortest(spec.markerM) + ":" + spec.dictionary;
}

cv::Ptr<cv::aruco::CharucoBoard> makeBoard(const BoardSpec& spec) {
  auto dictionary = cv::aruco::getPredefinedDictionary(spec.dictionaryId);
  return cv::aruco::CharucoBoard::create(spec.columns, spec.rows, static_cast<float>(spec.squareM),
                                         static_cast<float>(spec.markerM), dictionary);
}

cv::Mat boardImage(const BoardSpec& spec, int pixelsPerSquare) {
  cv::Mat image;
  makeBoard(spec)->draw(cv::Size(spec.columns * pixelsPerSquare, spec.rows * pixelsPerSquare), image, 0, 1);
  return image;
}

}  // namespace gw::calibration
