#include <cstring>
#include <random>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "semslam/core/file_util.h"
#include "semslam/core/so3.h"
#include "semslam/io/colmap_model.h"
#include "semslam/io/table.h"
#include "test_paths.h"
#include "test_util.h"

namespace semslam::io {
namespace {
namespace fs = std::filesystem;
using semslam::testing::CountFiles;
using semslam::testing::ScratchDir;
using semslam::testing::WriteText;

ColmapModel RandomModel(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-5, 5);
  ColmapModel m;
  m.cameras[1] = {1, "PINHOLE", 640, 480, {525.5, 524.25, 319.5, 239.5}};
  m.cameras[7] = {7, "OPENCV", 752, 480, {458.654, 457.296, 367.215, 248.375, -0.28, 0.07, 0.0002, 1.7e-5}};
  m.cameras[9] = {9, "SIMPLE_RADIAL", 100, 50, {50, 50, 25, 0.01}};
  for (uint32_t id : {1u, 2u, 5u}) {
    ColmapImage im;
    im.image_id = id;
    im.camera_id = id == 5 ? 7 : 1;
    im.cam_from_world =
        Rigid3d(ExpSO3(Eigen::Vector3d(u(rng), u(rng), u(rng)) * 0.3), Eigen::Vector3d(u(rng), u(rng), u(rng)));
    im.name = "frame_" + std::to_string(id) + ".png";
    const int n = id == 2 ? 0 : 5;  // image 2 has no keypoints (empty POINTS2D line)
    for (int k = 0; k < n; ++k) {
      im.points2d.emplace_back(u(rng) * 100, u(rng) * 100);
      im.point3d_ids.push_back(k % 2 ? -1 : 100 + k);
    }
    m.images[id] = im;
  }
  for (uint64_t id : {100ull, 102ull, 104ull}) {
    ColmapPoint3D p;
    p.point3d_id = id;
    p.xyz = Eigen::Vector3d(u(rng), u(rng), u(rng));
    p.rgb = {static_cast<uint8_t>(id), 7, 255};
    p.error = 0.5 + u(rng) * 0.01;
    p.track = {{1, static_cast<uint32_t>(id - 100)}, {5, static_cast<uint32_t>(id - 100)}};
    m.points3d[id] = p;
  }
  return m;
}

void ExpectSame(const ColmapModel& a, const ColmapModel& b) {
  ASSERT_EQ(a.cameras.size(), b.cameras.size());
  for (const auto& [id, c] : a.cameras) {
    const auto& d = b.cameras.at(id);
    EXPECT_EQ(c.camera_id, d.camera_id);
    EXPECT_EQ(c.model, d.model);
    EXPECT_EQ(c.width, d.width);
    EXPECT_EQ(c.height, d.height);
    EXPECT_EQ(c.params, d.params);
  }
  ASSERT_EQ(a.images.size(), b.images.size());
  for (const auto& [id, im] : a.images) {
    const auto& jm = b.images.at(id);
    EXPECT_EQ(im.image_id, jm.image_id);
    EXPECT_EQ(im.camera_id, jm.camera_id);
    EXPECT_EQ(im.name, jm.name);
    EXPECT_EQ(im.cam_from_world.rotation.coeffs(), jm.cam_from_world.rotation.coeffs());
    EXPECT_EQ(im.cam_from_world.translation, jm.cam_from_world.translation);
    EXPECT_EQ(im.points2d, jm.points2d);
    EXPECT_EQ(im.point3d_ids, jm.point3d_ids);
  }
  ASSERT_EQ(a.points3d.size(), b.points3d.size());
  for (const auto& [id, p] : a.points3d) {
    const auto& q = b.points3d.at(id);
    EXPECT_EQ(p.xyz, q.xyz);
    EXPECT_EQ(p.rgb, q.rgb);
    EXPECT_EQ(p.error, q.error);
    ASSERT_EQ(p.track.size(), q.track.size());
    for (size_t k = 0; k < p.track.size(); ++k) {
      EXPECT_EQ(p.track[k].image_id, q.track[k].image_id);
      EXPECT_EQ(p.track[k].point2d_idx, q.track[k].point2d_idx);
    }
  }
}

TEST(ColmapModel, TextAndBinaryRoundTripsAreExact) {
  const fs::path dir = ScratchDir();
  const ColmapModel m = RandomModel(3);
  for (bool binary : {true, false}) {
    const fs::path d = dir / (binary ? "bin" : "txt");
    ASSERT_TRUE(WriteColmapModel(d, m, binary).ok());
    EXPECT_TRUE(fs::exists(d / (binary ? "images.bin" : "images.txt")));
    auto back = ReadColmapModel(d);
    ASSERT_TRUE(back.ok()) << back.status().ToString();
    ExpectSame(m, *back);
  }
  // Binary converted to text and back stays identical.
  auto b = ReadColmapModel(dir / "bin");
  ASSERT_TRUE(WriteColmapModel(dir / "conv", *b, false).ok());
  ExpectSame(m, *ReadColmapModel(dir / "conv"));
}

TEST(ColmapModel, BinaryLayoutMatchesColmap) {
  const fs::path dir = ScratchDir();
  ColmapModel m;
  m.cameras[3] = {3, "PINHOLE", 640, 480, {1, 2, 3, 4}};
  ASSERT_TRUE(WriteColmapModel(dir, m, true).ok());
  // uint64 count, uint32 id, int32 model id (PINHOLE = 1), uint64 width, uint64 height, 4 doubles.
  std::string expected;
  auto put = [&](const void* p, size_t n) { expected.append(static_cast<const char*>(p), n); };
  const uint64_t count = 1, w = 640, h = 480;
  const uint32_t id = 3;
  const int32_t model_id = 1;
  const double params[4] = {1, 2, 3, 4};
  put(&count, 8);
  put(&id, 4);
  put(&model_id, 4);
  put(&w, 8);
  put(&h, 8);
  put(params, 32);
  EXPECT_EQ(*ReadFileToString(dir / "cameras.bin"), expected);
  const uint64_t zero = 0;
  EXPECT_EQ(*ReadFileToString(dir / "points3D.bin"), std::string(reinterpret_cast<const char*>(&zero), 8));
}

TEST(ColmapModel, ReadsColmapTextAndReportsErrors) {
  const fs::path dir = ScratchDir();
  WriteText(dir / "cameras.txt", "# Camera list\n1 SIMPLE_PINHOLE 3072 2304 2559.81 1536 1152\n");
  WriteText(dir / "images.txt",
            "# Image list\n#\n1 0.851773 0.0165051 0.503764 -0.142941 -0.737434 1.02973 3.74354 1 P1180141.JPG\n"
            "2362.39 248.498 58396 1784.7 268.254 59027 1784.7 268.254 -1\n");
  WriteText(dir / "points3D.txt", "# 3D point list\n58396 0.5 0.25 3 255 128 0 0.8 1 0 2 5\n");
  auto m = ReadColmapModel(dir);
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  const auto& im = m->images.at(1);
  EXPECT_EQ(im.name, "P1180141.JPG");
  EXPECT_EQ(im.points2d.size(), 3u);
  EXPECT_EQ(im.point3d_ids[2], -1);
  EXPECT_DOUBLE_EQ(im.cam_from_world.translation.y(), 1.02973);
  EXPECT_EQ(m->points3d.at(58396).track.size(), 2u);
  EXPECT_EQ(m->cameras.at(1).params.size(), 3u);

  WriteText(dir / "points3D.txt", "# 3D point list\n58396 0.5 0.25 3 255 128 0 0.8 1\n");
  EXPECT_ERROR_AT(ReadColmapModel(dir).status(), "points3D.txt", 2);
  WriteText(dir / "points3D.txt", "");
  WriteText(dir / "images.txt",
            "# Image list\n1 0.851773 0.0165051 0.503764 -0.142941 -0.737434 1.02973 3.74354 1 a.jpg\n1 2\n");
  EXPECT_ERROR_AT(ReadColmapModel(dir).status(), "images.txt", 3);
  WriteText(dir / "images.txt", "1 2 0 0 0 0 0 0 1 a.jpg\n\n");
  EXPECT_ERROR_AT(ReadColmapModel(dir).status(), "images.txt", 1);  // non-unit quaternion
  WriteText(dir / "cameras.txt", "1 PINHOLE 640 480 500 500 320\n");
  EXPECT_ERROR_AT(ReadColmapModel(dir).status(), "cameras.txt", 1);

  // Truncated binary.
  const fs::path bin = dir / "bin";
  ASSERT_TRUE(WriteColmapModel(bin, RandomModel(4), true).ok());
  const std::string images = *ReadFileToString(bin / "images.bin");
  WriteText(bin / "images.bin", images.substr(0, images.size() - 5));
  auto t = ReadColmapModel(bin);
  EXPECT_ERROR_AT(t.status(), "images.bin", 0);
  EXPECT_NE(t.status().message().find("truncated"), std::string::npos) << t.status().message();
  EXPECT_EQ(ReadColmapModel(dir / "none").status().code(), StatusCode::kNotFound);
}

TEST(ColmapModel, InvalidModelIsNotWritten) {
  const fs::path dir = ScratchDir();
  ColmapModel m = RandomModel(5);
  m.cameras[1].params.pop_back();
  EXPECT_FALSE(WriteColmapModel(dir / "m", m, true).ok());
  EXPECT_FALSE(fs::exists(dir / "m" / "cameras.bin"));
}

ResultTable SampleTable() {
  ResultTable t({"method", "ATE [m]", "frames", "note"});
  t.title = "fr1/xyz";
  EXPECT_TRUE(t.AddRow({std::string("ours"), 0.0123456, int64_t{798}, std::monostate{}}).ok());
  EXPECT_TRUE(t.AddRow({std::string("ORB, \"mono\""), 1.5, int64_t{-1}, std::string("50% & $x_1$")}).ok());
  return t;
}

// Minimal RFC 4180 reader used as an oracle.
std::vector<std::vector<std::string>> ParseCsv(const std::string& s) {
  std::vector<std::vector<std::string>> rows(1, std::vector<std::string>(1));
  bool quoted = false;
  for (size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (quoted) {
      if (c == '"' && i + 1 < s.size() && s[i + 1] == '"')
        rows.back().back() += '"', ++i;
      else if (c == '"')
        quoted = false;
      else
        rows.back().back() += c;
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      rows.back().emplace_back();
    } else if (c == '\r') {
    } else if (c == '\n') {
      rows.emplace_back(1);
    } else {
      rows.back().back() += c;
    }
  }
  if (rows.back().size() == 1 && rows.back()[0].empty()) rows.pop_back();
  return rows;
}

// COLMAP's dense array layout: "w&h&c&" then float32 little-endian, channel-planar, row-major.
// COLMAP's pixel centres are at 0.5, semslam's at 0: the principal point moves by 0.5 each way.
TEST(ColmapModel, PinholeCamerasConvertAndOtherModelsSayToUndistort) {
  io::ColmapCamera c;
  c.camera_id = 3;
  c.model = "SIMPLE_PINHOLE";
  c.width = 640;
  c.height = 480;
  c.params = {500.0, 320.0, 240.0};
  auto cam = io::PinholeFromColmapCamera(c, "cameras.txt");
  ASSERT_TRUE(cam.ok()) << cam.status().ToString();
  EXPECT_EQ(cam->fx, 500.0);
  EXPECT_EQ(cam->fy, 500.0);
  EXPECT_EQ(cam->cx, 319.5);
  EXPECT_EQ(cam->cy, 239.5);
  const io::ColmapCamera back = io::ColmapCameraFromPinhole(*cam, 3);
  EXPECT_EQ(back.model, "PINHOLE");
  EXPECT_EQ(back.params, (std::vector<double>{500.0, 500.0, 320.0, 240.0}));
  c.model = "PINHOLE";
  c.params = {500.0, 510.0, 320.0, 240.0};
  ASSERT_TRUE(io::PinholeFromColmapCamera(c, "cameras.txt").ok());
  EXPECT_EQ(io::PinholeFromColmapCamera(c, "cameras.txt")->fy, 510.0);
  c.model = "OPENCV";
  c.params.assign(8, 0.0);
  auto bad = io::PinholeFromColmapCamera(c, "sparse/cameras.bin");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("sparse/cameras.bin"), std::string::npos) << bad.status().message();
  EXPECT_NE(bad.status().message().find("image_undistorter"), std::string::npos) << bad.status().message();
  c.model = "PINHOLE";
  c.params = {-1.0, 500.0, 320.0, 240.0};
  EXPECT_FALSE(io::PinholeFromColmapCamera(c, "cameras.txt").ok());
}

TEST(ColmapDenseArray, LayoutMatchesColmapAndRoundTripsExactly) {
  const auto dir = ScratchDir();
  Image<float> normal(3, 2, 3, 0.0f);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 3; ++x)
      for (int c = 0; c < 3; ++c) normal.at(x, y, c) = static_cast<float>(100 * c + 10 * y + x) + 0.25f;
  ASSERT_TRUE(io::WriteColmapDenseArray(dir / "n.geometric.bin", normal).ok());
  const std::string bytes = ReadFileToString(dir / "n.geometric.bin").value();
  ASSERT_EQ(bytes.substr(0, 6), "3&2&3&");
  ASSERT_EQ(bytes.size(), 6u + 18u * 4u);
  float v = 0;
  std::memcpy(&v, bytes.data() + 6 + 4 * 4, 4);  // channel 0, row 1, column 1
  EXPECT_EQ(v, 11.25f);
  std::memcpy(&v, bytes.data() + 6 + 4 * (6 + 2), 4);  // channel 1, row 0, column 2
  EXPECT_EQ(v, 102.25f);
  auto back = io::ReadColmapDenseArray(dir / "n.geometric.bin");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_TRUE(*back == normal);
  DepthImage depth(4, 3, 1, 0.0f);
  depth.at(2, 1) = 61.5f;
  ASSERT_TRUE(io::WriteColmapDenseArray(dir / "d.bin", depth).ok());
  EXPECT_TRUE(io::ReadColmapDenseArray(dir / "d.bin").value() == depth);
  // A header that does not match the data, and a missing header, name the file.
  ASSERT_TRUE(AtomicWriteString(dir / "bad.bin", "4&3&1&" + std::string(8, '\0')).ok());
  auto bad = io::ReadColmapDenseArray(dir / "bad.bin");
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(bad.status().message().find("bad.bin"), std::string::npos);
  ASSERT_TRUE(AtomicWriteString(dir / "text.bin", "hello").ok());
  EXPECT_EQ(io::ReadColmapDenseArray(dir / "text.bin").status().code(), StatusCode::kInvalidArgument);
}

TEST(ResultTable, FormatsAndRoundTrips) {
  const ResultTable t = SampleTable();
  ResultTable bad({"a", "b"});
  EXPECT_FALSE(bad.AddRow({int64_t{1}}).ok());

  const auto csv = ParseCsv(t.ToCsv());
  ASSERT_EQ(csv.size(), 3u);
  EXPECT_EQ(csv[0], (std::vector<std::string>{"method", "ATE [m]", "frames", "note"}));
  EXPECT_EQ(csv[1], (std::vector<std::string>{"ours", "0.0123", "798", ""}));
  EXPECT_EQ(csv[2], (std::vector<std::string>{"ORB, \"mono\"", "1.5000", "-1", "50% & $x_1$"}));

  const auto j = nlohmann::json::parse(t.ToJson());
  EXPECT_EQ(j["title"], "fr1/xyz");
  EXPECT_EQ(j["columns"].size(), 4u);
  EXPECT_EQ(j["rows"][0]["ATE [m]"].get<double>(), 0.0123456);  // full precision
  EXPECT_EQ(j["rows"][0]["frames"].get<int64_t>(), 798);
  EXPECT_TRUE(j["rows"][0]["note"].is_null());
  EXPECT_EQ(j["rows"][1]["method"], "ORB, \"mono\"");

  const std::string md = t.ToMarkdown();
  EXPECT_NE(md.find("| method | ATE [m] | frames | note |\n| --- | ---: | ---: | --- |\n"), std::string::npos) << md;
  EXPECT_NE(md.find("| ours | 0.0123 | 798 |  |"), std::string::npos) << md;

  const std::string tex = t.ToLatex();
  EXPECT_NE(tex.find("\\begin{tabular}{lrrl}"), std::string::npos) << tex;
  EXPECT_NE(tex.find("ORB, \"mono\" & 1.5000 & -1 & 50\\% \\& \\$x\\_1\\$ \\\\"), std::string::npos) << tex;
  EXPECT_NE(tex.find("\\caption{fr1/xyz}"), std::string::npos);

  ResultTable p = t;
  p.set_precision(2);
  EXPECT_EQ(ParseCsv(p.ToCsv())[1][1], "0.01");
}

TEST(ResultTable, WriteByExtension) {
  const fs::path dir = ScratchDir();
  const ResultTable t = SampleTable();
  for (const char* ext : {".md", ".csv", ".json", ".tex"}) {
    const fs::path p = dir / (std::string("t") + ext);
    ASSERT_TRUE(t.Write(p).ok());
    const std::string expected = std::string(ext) == ".md"     ? t.ToMarkdown()
                                 : std::string(ext) == ".csv"  ? t.ToCsv()
                                 : std::string(ext) == ".json" ? t.ToJson()
                                                               : t.ToLatex();
    EXPECT_EQ(*ReadFileToString(p), expected);
  }
  EXPECT_FALSE(t.Write(dir / "t.xlsx").ok());
  EXPECT_EQ(CountFiles(dir), 4u);
}

}  // namespace
}  // namespace semslam::io
