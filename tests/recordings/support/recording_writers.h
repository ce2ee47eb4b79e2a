// The recordings tests' independent writers, run from C++: ROS 1 bags by Debian's python3-rosbag
// (tests/recordings/write_bag.py) and ROS 2 MCAP files by the reference TypeScript implementation
// (tests/recordings/write_mcap.js, npm peers from scripts/install-test-peers.sh), and the shared
// frames they were written from, read as the sensors stage reads files.
#pragma once

#include "core/frame.h"
#include "document/input_source.h"

#include <QStringList>

#include <string>
#include <vector>

namespace gw::test {

std::string scratch(const std::string& name);  // in the running test's scratch folder

// The recording opened through the format registry with these topics.
Result<document::OpenedInput> openRecording(const std::string& path, sensors::TopicChoice topics);
// The error of opening it, or of reading its frame 0 when it opens ("" when both succeed).
std::string firstError(const std::string& path, sensors::TopicChoice topics);

// Writes a bag (write_bag.py KIND OUT DATA_DIR EXTRA...); "" on success, else what went wrong.
std::string writeBag(const std::string& kind, const std::string& out, const QStringList& extra = {});
// Writes the Redwood MCAP with the given chunk compression; "" on success. `extra` goes to
// write_mcap.js after it (--frames N, --colour-file FILE).
std::string writeMcap(const std::string& out, const std::string& compression, const QStringList& extra = {});

// The hostile images of fuzz/regressions/image_decode/ that a recording may carry as its colour
// CompressedImage: QtTest data columns "regression" (the file) and "reason" (what the refusal
// says), one row each; and the image of a row written to the scratch folder (without the fuzz
// harness's byte 0), its path returned ("" when the regression file is missing).
void hostileImageRows();
std::string hostileImage(const QString& regression);

// The shared frames: TUM (depth scale 5000) and Redwood frame i (depth scale 1000), both with
// fx = fy = 525, cx = 319.5, cy = 239.5.
Frame tumFrame();
Frame redwoodFrame(int index);
// Redwood's trajectory.log: camera-to-world per frame.
std::vector<Eigen::Isometry3d> redwoodPoses();

// The largest coordinate gap between two frames' points, over the pixels where both have one;
// infinity when the frames differ in size or in which pixels have a point.
double maxPointGap(const Frame& a, const Frame& b);
// The largest colour difference of any pixel channel (infinity when the sizes differ).
double maxColourGap(const Frame& a, const Frame& b);
double meanColourGap(const Frame& a, const Frame& b);

// A copy of `path` cut to its first `bytes`, or with byte `at` flipped.
void writeTruncated(const std::string& path, const std::string& out, std::uint64_t bytes);
void writeFlipped(const std::string& path, const std::string& out, std::uint64_t at);

}  // namespace gw::test
