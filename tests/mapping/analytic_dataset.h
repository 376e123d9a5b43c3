// The analytic scene (analytic_scene.h) written as a synth-layout dataset on disk (rgb/, depth/,
// groundtruth.txt, calibration.yaml) and a segment-style label folder: the input of the tool tests.
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "analytic_scene.h"
#include "semslam/core/file_util.h"
#include "semslam/core/label_set.h"
#include "semslam/core/trajectory.h"
#include "semslam/io/calibration_io.h"
#include "semslam/io/image_io.h"
#include "semslam/io/trajectory_io.h"

namespace semslam::mapping {
namespace fs = std::filesystem;

inline std::string FrameName(int i) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.6f", 1.0 + i / 30.0);
  return buf;
}

// Writes the synth layout for the analytic scene; returns the rendered frames.
inline std::vector<RenderedFrame> WriteDataset(const fs::path& dir, const Scene& scene) {
  fs::create_directories(dir / "rgb");
  fs::create_directories(dir / "depth");
  std::vector<RenderedFrame> frames;
  std::string rgb_txt = "# color images\n", depth_txt = "# depth images\n";
  Trajectory gt;
  const auto poses = ViewPoses();
  for (size_t i = 0; i < poses.size(); ++i) {
    frames.push_back(Render(scene, poses[i]));
    const std::string name = FrameName(static_cast<int>(i));
    EXPECT_TRUE(io::WriteColorImage(dir / "rgb" / (name + ".png"), frames.back().color).ok());
    EXPECT_TRUE(io::WriteDepthPng(dir / "depth" / (name + ".png"), frames.back().depth, 5000.0).ok());
    rgb_txt += name + " rgb/" + name + ".png\n";
    depth_txt += name + " depth/" + name + ".png\n";
    EXPECT_TRUE(gt.Append(ParseSecondsToNs(name).value(), poses[i]).ok());
  }
  EXPECT_TRUE(AtomicWriteString(dir / "rgb.txt", rgb_txt).ok());
  EXPECT_TRUE(AtomicWriteString(dir / "depth.txt", depth_txt).ok());
  EXPECT_TRUE(io::WriteTrajectory(dir / "groundtruth.txt", gt).ok());
  io::Calibration calib;
  calib.camera = frames[0].camera;
  calib.depth_units_per_metre = 5000.0;
  EXPECT_TRUE(io::WriteCalibrationYaml(dir / "calibration.yaml", calib).ok());
  EXPECT_TRUE(AtomicWriteString(dir / "semslam_synth.json", "{}\n").ok());
  return frames;
}

inline void WriteLabels(const fs::path& dir, const std::vector<RenderedFrame>& frames, int shrink = 1) {
  fs::create_directories(dir / "labels");
  fs::create_directories(dir / "confidence");
  for (size_t i = 0; i < frames.size(); ++i) {
    const LabelImage& full = frames[i].labels;
    LabelImage lab(full.width() / shrink, full.height() / shrink, 1, 0);
    for (int y = 0; y < lab.height(); ++y)
      for (int x = 0; x < lab.width(); ++x) lab.at(x, y) = full.at(x * shrink, y * shrink);
    LabelImage conf(lab.width(), lab.height(), 1, static_cast<uint16_t>(0.8 * 65535));
    EXPECT_TRUE(io::WriteLabelPng(dir / "labels" / (FrameName(static_cast<int>(i)) + ".png"), lab).ok());
    EXPECT_TRUE(io::WriteLabelPng(dir / "confidence" / (FrameName(static_cast<int>(i)) + ".png"), conf).ok());
  }
  EXPECT_TRUE(IndoorLabelSet().WriteCsv(dir / "labels.csv").ok());
}

}  // namespace semslam::mapping
