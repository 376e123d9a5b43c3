// Tiny dataset fixtures written with OpenCV directly (independent of libs/io), and helpers.
#pragma once

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "semslam/datasets/frame_source.h"

namespace semslam::testing {

inline void WriteText(const std::filesystem::path& path, const std::string& text) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out << text;
}

inline std::string ReadText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Colour image whose pixel (x, y) is (x + seed, y + seed, seed) mod 256 (RGB), written as BGR.
inline void WriteColorPng(const std::filesystem::path& path, int w, int h, int seed) {
  std::filesystem::create_directories(path.parent_path());
  cv::Mat bgr(h, w, CV_8UC3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) bgr.at<cv::Vec3b>(y, x) = cv::Vec3b(seed % 256, (y + seed) % 256, (x + seed) % 256);
  ASSERT_TRUE(cv::imwrite(path.string(), bgr));
}

// 16-bit depth whose raw value at (x, y) is base + x + 2 y (0 where `hole` says so).
inline void WriteDepthPng(const std::filesystem::path& path, int w, int h, int base) {
  std::filesystem::create_directories(path.parent_path());
  cv::Mat d(h, w, CV_16UC1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) d.at<uint16_t>(y, x) = static_cast<uint16_t>(base + x + 2 * y);
  d.at<uint16_t>(0, 0) = 0;  // one invalid pixel
  ASSERT_TRUE(cv::imwrite(path.string(), d));
}

inline std::string Sec(double t) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.6f", t);
  return buf;
}

// A TUM folder: n frames at 30 Hz from t0, depth stamps shifted by depth_shift, GT at 100 Hz
// from gt_t0 to gt_t1 with translation (t - t0, 0, 0) and identity rotation.
struct TumFixture {
  std::filesystem::path dir;
  int n = 4, w = 32, h = 24;
  double t0 = 100.0, depth_shift = 0.004;
  double gt_t0 = 99.9, gt_t1 = 101.0;
  int depth_base = 5000;  // 1 m at 5000 units per metre
  std::vector<double> rgb_t, depth_t;

  void Write() {
    std::string rgb = "# color images\n# timestamp filename\n", depth = "# depth maps\n# timestamp filename\n";
    rgb_t.clear();
    depth_t.clear();
    for (int i = 0; i < n; ++i) {
      const double tr = t0 + i / 30.0, td = tr + depth_shift;
      rgb_t.push_back(std::stod(Sec(tr)));
      depth_t.push_back(std::stod(Sec(td)));
      rgb += Sec(tr) + " rgb/" + Sec(tr) + ".png\n";
      depth += Sec(td) + " depth/" + Sec(td) + ".png\n";
      WriteColorPng(dir / "rgb" / (Sec(tr) + ".png"), w, h, i);
      WriteDepthPng(dir / "depth" / (Sec(td) + ".png"), w, h, depth_base + 100 * i);
    }
    WriteText(dir / "rgb.txt", rgb);
    WriteText(dir / "depth.txt", depth);
    std::string gt = "# ground truth trajectory\n# timestamp tx ty tz qx qy qz qw\n";
    for (int k = 0;; ++k) {
      const double t = gt_t0 + k * 0.01;
      if (t > gt_t1 + 1e-9) break;
      char buf[200];
      std::snprintf(buf, sizeof(buf), "%.4f %.6f 0 0 0 0 0 1\n", t, t - t0);
      gt += buf;
    }
    WriteText(dir / "groundtruth.txt", gt);
  }
};

// Open options that report error diagnostics instead of failing (tests read them back).
inline datasets::OpenOptions LenientOpenOptions() {
  datasets::OpenOptions o;
  o.fail_on_error_diagnostics = false;
  return o;
}

inline bool HasDiagnostic(const datasets::FrameSource& s, const std::string& code, datasets::Severity sev) {
  for (const auto& d : s.diagnostics())
    if (d.code == code && d.severity == sev) return true;
  return false;
}

inline std::string AllDiagnostics(const datasets::FrameSource& s) {
  std::string out;
  for (const auto& d : s.diagnostics())
    out += std::string(datasets::SeverityName(d.severity)) + " " + d.code + ": " + d.message + "\n";
  return out;
}

inline const datasets::Diagnostic* FindDiagnostic(const datasets::FrameSource& s, const std::string& code) {
  for (const auto& d : s.diagnostics())
    if (d.code == code) return &d;
  return nullptr;
}

}  // namespace semslam::testing
