// Bounded parsing (issue 14): every count read from a header is checked against the bytes left
// before anything is allocated, format detection reads only the first data line, and number
// parsers reject overflow (stamps, indices, counts) while accepting what the format allows.
#include <cstring>
#include <limits>

#include <gtest/gtest.h>

#include "semslam/core/file_util.h"
#include "semslam/core/label_set.h"
#include "semslam/io/calibration_io.h"
#include "semslam/io/colmap_model.h"
#include "semslam/io/imu_io.h"
#include "semslam/io/ply.h"
#include "semslam/io/trajectory_io.h"
#include "test_paths.h"
#include "test_util.h"

namespace semslam::io {
namespace {
namespace fs = std::filesystem;
using semslam::testing::ScratchDir;
using semslam::testing::WriteText;

bool Contains(const Status& s, const std::string& what) { return s.message().find(what) != std::string::npos; }

const std::string kXyz = "property float x\nproperty float y\nproperty float z\n";

// ---------------- PLY ----------------

TEST(BoundedPly, BinaryFaceCountBeyondTheFileIsAnErrorBeforeAllocating) {
  const fs::path dir = ScratchDir();
  std::string ply = "ply\nformat binary_little_endian 1.0\nelement vertex 3\n" + kXyz +
                    "element face 1000000000000\nproperty list uchar int vertex_indices\nend_header\n";
  const float v[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  ply.append(reinterpret_cast<const char*>(v), sizeof(v));
  ply.push_back(3);
  const int32_t f[3] = {0, 1, 2};
  ply.append(reinterpret_cast<const char*>(f), sizeof(f));
  ASSERT_LT(ply.size(), 300u);  // the 217-byte file
  WriteText(dir / "huge_faces.ply", ply);
  const Status st = ReadPly(dir / "huge_faces.ply").status();  // was std::bad_alloc
  EXPECT_EQ(st.code(), StatusCode::kParseError);
  EXPECT_ERROR_AT(st, "huge_faces.ply", 7);  // the element's header line
  EXPECT_TRUE(Contains(st, "element 'face' declares 1000000000000 records")) << st.message();
}

TEST(BoundedPly, AsciiCountsAboveTheLimitOrTheFileAreErrors) {
  const fs::path dir = ScratchDir();
  struct Case {
    std::string name, element_line, expected;
  };
  for (const Case& c : {Case{"v4e9.ply", "element vertex 4000000000", "more than the limit of 2147483647"},
                        Case{"f2p63m1.ply", "element face 9223372036854775807", "more than the limit"},
                        Case{"f2p63.ply", "element face 9223372036854775808", "expected 'element <name> <count>'"},
                        Case{"v1e6.ply", "element vertex 1000000", "declares 1000000 records"}}) {
    SCOPED_TRACE(c.name);
    const bool face = c.element_line.find("face") != std::string::npos;
    const std::string ply =
        "ply\nformat ascii 1.0\n" +
        (face ? "element vertex 3\n" + kXyz + c.element_line + "\nproperty list uchar int vertex_indices\n"
              : c.element_line + "\n" + kXyz) +
        "end_header\n0 0 0\n1 0 0\n0 1 0\n" + (face ? "3 0 1 2\n" : "");
    WriteText(dir / c.name, ply);
    const Status st = ReadPly(dir / c.name).status();
    EXPECT_FALSE(st.ok());
    EXPECT_ERROR_AT(st, c.name, face ? 7 : 3);
    EXPECT_TRUE(Contains(st, c.expected)) << st.message();
  }
}

std::string AsciiTriangle(const std::string& faces_count, const std::string& body_faces) {
  return "ply\nformat ascii 1.0\nelement vertex 3\n" + kXyz + "element face " + faces_count +
         "\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n" + body_faces;
}

TEST(BoundedPly, AsciiDataAfterTheDeclaredRecordsIsAnError) {
  const fs::path dir = ScratchDir();
  WriteText(dir / "extra_face.ply", AsciiTriangle("1", "3 0 1 2\n3 0 2 1\n"));
  const Status st = ReadPly(dir / "extra_face.ply").status();
  EXPECT_ERROR_AT(st, "extra_face.ply", 14);
  EXPECT_TRUE(Contains(st, "data after the declared 1 faces")) << st.message();

  WriteText(dir / "extra_vertex.ply",
            "ply\nformat ascii 1.0\nelement vertex 1\n" + kXyz + "end_header\n0 0 0\n1 1 1\n");
  const Status sv = ReadPly(dir / "extra_vertex.ply").status();
  EXPECT_ERROR_AT(sv, "extra_vertex.ply", 9);
  EXPECT_TRUE(Contains(sv, "data after the declared 1 vertices")) << sv.message();

  // Blank lines at the end are not data; the declared counts still read exactly.
  WriteText(dir / "blank_tail.ply", AsciiTriangle("1", "3 0 1 2\n\n  \n"));
  auto ok = ReadPly(dir / "blank_tail.ply");
  ASSERT_TRUE(ok.ok()) << ok.status().ToString();
  EXPECT_EQ(ok->num_faces(), 1u);
}

TEST(BoundedPly, FaceIndicesAndListLengthsAreChecked) {
  const fs::path dir = ScratchDir();
  struct Case {
    std::string name, face, expected;
  };
  for (const Case& c : {Case{"idx_huge.ply", "3 0 1 3.3e27\n", "refers to vertex 3.3e+27 but there are 3 vertices"},
                        Case{"idx_frac.ply", "3 0 1 1.5\n", "refers to vertex 1.5"},
                        Case{"idx_nan.ply", "3 0 1 nan\n", "refers to vertex nan"},
                        Case{"len_huge.ply", "2000000 0 1 2\n", "bad list length 2000000"},
                        Case{"len_e27.ply", "3.3e27 0 1 2\n", "bad list length 3.3e+27"}}) {
    SCOPED_TRACE(c.name);
    WriteText(dir / c.name, AsciiTriangle("1", c.face));
    const Status st = ReadPly(dir / c.name).status();
    EXPECT_EQ(st.code(), StatusCode::kParseError);
    EXPECT_ERROR_AT(st, c.name, 13);
    EXPECT_TRUE(Contains(st, c.expected)) << st.message();
  }
}

TEST(BoundedPly, VertexCoordinatesMustBeFiniteFloats) {
  const fs::path dir = ScratchDir();
  const std::string head = "ply\nformat ascii 1.0\nelement vertex 2\n" + kXyz + "end_header\n0 0 0\n";
  WriteText(dir / "big.ply", head + "3e38 -3e38 1\n");  // finite floats: valid input
  auto big = ReadPly(dir / "big.ply");
  ASSERT_TRUE(big.ok()) << big.status().ToString();
  EXPECT_EQ(big->vertices[1].x(), 3e38f);
  for (const std::string& bad : {std::string("nan 0 0"), std::string("0 inf 0"), std::string("0 0 1e39")}) {
    SCOPED_TRACE(bad);
    WriteText(dir / "bad.ply", head + bad + "\n");
    const Status st = ReadPly(dir / "bad.ply").status();
    EXPECT_ERROR_AT(st, "bad.ply", 9);
    EXPECT_TRUE(Contains(st, "vertex 1 has an invalid")) << st.message();
  }
  // Binary: a NaN coordinate names the vertex too.
  std::string bin = "ply\nformat binary_little_endian 1.0\nelement vertex 2\n" + kXyz + "end_header\n";
  const float v[6] = {0, 0, 0, 1, std::numeric_limits<float>::quiet_NaN(), 0};
  bin.append(reinterpret_cast<const char*>(v), sizeof(v));
  WriteText(dir / "bin_nan.ply", bin);
  const Status sb = ReadPly(dir / "bin_nan.ply").status();
  EXPECT_ERROR_AT(sb, "bin_nan.ply", 0);
  EXPECT_TRUE(Contains(sb, "vertex 1 has an invalid 'y' value nan")) << sb.message();
}

TEST(BoundedPly, BinaryVertexCountBeyondTheDataIsTruncatedBeforeAllocating) {
  const fs::path dir = ScratchDir();
  std::string bin = "ply\nformat binary_little_endian 1.0\nelement vertex 100000000\n" + kXyz + "end_header\n";
  const float v[6] = {0, 0, 0, 1, 1, 1};
  bin.append(reinterpret_cast<const char*>(v), sizeof(v));
  WriteText(dir / "short.ply", bin);
  const Status st = ReadPly(dir / "short.ply").status();
  EXPECT_ERROR_AT(st, "short.ply", 3);
  EXPECT_TRUE(Contains(st, "truncated PLY: element 'vertex' declares 100000000 records of at least 12 bytes"))
      << st.message();
  // An element without properties occupies no bytes: any count within the limit reads as nothing.
  WriteText(dir / "empty_el.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 2\n" + kXyz +
                                      "element marker 2000000000\nend_header\n" +
                                      std::string(reinterpret_cast<const char*>(v), sizeof(v)));
  auto m = ReadPly(dir / "empty_el.ply");
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  EXPECT_EQ(m->num_vertices(), 2u);
}

// ---------------- trajectories ----------------

TEST(BoundedTrajectory, FormatDetectionLooksAtTheFirstDataLineOnly) {
  const fs::path dir = ScratchDir();
  std::string junk;
  for (int i = 0; i < 200000; ++i) junk += "a\n";
  WriteText(dir / "a.txt", junk);
  const auto f = DetectTrajectoryFormat(dir / "a.txt");
  EXPECT_ERROR_AT(f.status(), "a.txt", 1);
  EXPECT_TRUE(Contains(f.status(), "found 1 values")) << f.status().message();
  const Status st = ReadTrajectory(dir / "a.txt").status();
  EXPECT_EQ(st.code(), StatusCode::kParseError);
  EXPECT_ERROR_AT(st, "a.txt", 1);
  // Comments and blank lines before the first data line are skipped, as before.
  WriteText(dir / "c.txt", "# x\n\n  # y\n1.0 0 0 0 0 0 0 1\n" + junk);
  EXPECT_EQ(*DetectTrajectoryFormat(dir / "c.txt"), TrajectoryFormat::kTum);
  EXPECT_ERROR_AT(ReadTrajectory(dir / "c.txt").status(), "c.txt", 5);
  WriteText(dir / "e.csv", "#timestamp,x\n");
  EXPECT_EQ(*DetectTrajectoryFormat(dir / "e.csv"), TrajectoryFormat::kEuroc);
}

TEST(BoundedTrajectory, HugeLinesAreCountedNotTokenized) {
  const fs::path dir = ScratchDir();
  std::string wide = "1.0";
  for (int i = 0; i < 100000; ++i) wide += " 0";
  WriteText(dir / "wide.txt", "0.5 0 0 0 0 0 0 1\n" + wide + "\n");
  const Status st = ReadTrajectory(dir / "wide.txt").status();
  EXPECT_ERROR_AT(st, "wide.txt", 2);
  EXPECT_TRUE(Contains(st, "found 100001")) << st.message();
  TrajectoryReadOptions euroc;
  euroc.format = TrajectoryFormat::kEuroc;
  WriteText(dir / "wide.csv", "1,0,0,0,1,0,0,0,5,x\n");  // extra columns are still numbers
  const Status se = ReadTrajectory(dir / "wide.csv", euroc).status();
  EXPECT_ERROR_AT(se, "wide.csv", 1);
  EXPECT_TRUE(Contains(se, "column 10")) << se.message();
  WriteText(dir / "ok.csv", "1,0,0,0,1,0,0,0,5,6,\n2,0,0,0,1,0,0,0\n");
  auto ok = ReadTrajectory(dir / "ok.csv", euroc);
  ASSERT_TRUE(ok.ok()) << ok.status().ToString();
  EXPECT_EQ(ok->size(), 2u);
}

TEST(BoundedTrajectory, StampsOutOfInt64NanosecondsAreErrorsNotDuplicates) {
  const fs::path dir = ScratchDir();
  // 10e9 s and 11e9 s used to overflow llround into INT64_MIN twice: "duplicated stamp".
  WriteText(dir / "big.txt", "1.0 0 0 0 0 0 0 1\n10e9 0 0 0 0 0 0 1\n11e9 0 0 0 0 0 0 1\n");
  TrajectoryReadOptions keep;
  keep.duplicate_stamps = DuplicateStamps::kKeepLast;
  for (const auto& o : {TrajectoryReadOptions{}, keep}) {
    const Status st = ReadTrajectory(dir / "big.txt", o).status();
    EXPECT_EQ(st.code(), StatusCode::kParseError);
    EXPECT_ERROR_AT(st, "big.txt", 2);
    EXPECT_TRUE(Contains(st, "'10e9' is out of range")) << st.message();
  }
  WriteText(dir / "neg.txt", "-1e10 0 0 0 0 0 0 1\n");
  EXPECT_ERROR_AT(ReadTrajectory(dir / "neg.txt").status(), "neg.txt", 1);
  WriteText(dir / "ninedigits.txt", "9223372036.9 0 0 0 0 0 0 1\n");
  EXPECT_ERROR_AT(ReadTrajectory(dir / "ninedigits.txt").status(), "ninedigits.txt", 1);
  // Inside int64 but outside the stamp range (|t| <= 2^62 - 1 ns, 4.6e9 s).
  WriteText(dir / "beyond.txt", "1.5e9 0 0 0 0 0 0 1\n9.2e9 0 0 0 0 0 0 1\n");
  const Status sb = ReadTrajectory(dir / "beyond.txt").status();
  EXPECT_ERROR_AT(sb, "beyond.txt", 2);
  EXPECT_TRUE(Contains(sb, "'9.2e9' is out of range")) << sb.message();
  // In range, in scientific notation: still exact.
  WriteText(dir / "sci.txt", "1.5e9 0 0 0 0 0 0 1\n4.6e9 0 0 0 0 0 0 1\n");
  auto sci = ReadTrajectory(dir / "sci.txt");
  ASSERT_TRUE(sci.ok()) << sci.status().ToString();
  EXPECT_EQ(sci->stamp(0), 1500000000000000000LL);
  EXPECT_EQ(sci->stamp(1), 4600000000000000000LL);

  // EuRoC integer stamps beyond int64; KITTI times beyond int64 ns.
  TrajectoryReadOptions euroc;
  euroc.format = TrajectoryFormat::kEuroc;
  WriteText(dir / "big.csv", "1,0,0,0,1,0,0,0\n99999999999999999999,0,0,0,1,0,0,0\n");
  EXPECT_ERROR_AT(ReadTrajectory(dir / "big.csv", euroc).status(), "big.csv", 2);
  WriteText(dir / "min.csv", "1,0,0,0,1,0,0,0\n-9223372036854775808,0,0,0,1,0,0,0\n");
  const Status sm = ReadTrajectory(dir / "min.csv", euroc).status();
  EXPECT_ERROR_AT(sm, "min.csv", 2);
  EXPECT_TRUE(Contains(sm, "out of range")) << sm.message();
  WriteText(dir / "k.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1 0 0 0 0 1 0\n");
  WriteText(dir / "k_times.txt", "0\n1e10\n");
  const Status sk = ReadTrajectory(dir / "k.txt").status();
  EXPECT_ERROR_AT(sk, "k_times.txt", 2);
  EXPECT_TRUE(Contains(sk, "out of range")) << sk.message();
}

TEST(BoundedTrajectory, SubnormalValuesAreAccepted) {
  const fs::path dir = ScratchDir();
  WriteText(dir / "sub.txt", "1.0 1e-310 0 -4.9e-324 0 0 0 1\n");
  auto t = ReadTrajectory(dir / "sub.txt");
  ASSERT_TRUE(t.ok()) << t.status().ToString();
  EXPECT_EQ(t->pose(0).translation.x(), 1e-310);
  EXPECT_EQ(t->pose(0).translation.z(), -4.9e-324);
  WriteText(dir / "over.txt", "1.0 1e309 0 0 0 0 0 1\n");  // overflow stays an error
  EXPECT_ERROR_AT(ReadTrajectory(dir / "over.txt").status(), "over.txt", 1);
}

TEST(BoundedTrajectory, PoseFileIndicesWhoseStampOverflowsAreErrors) {
  const std::string identity = "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n";
  for (const std::string name : {"frame-99999999999999999999.pose.txt", "frame-9999999999.pose.txt"}) {
    SCOPED_TRACE(name);
    const fs::path dir = ScratchDir();
    WriteText(dir / "frame-000000.pose.txt", identity);
    WriteText(dir / name, identity);
    const Status st = ReadTrajectory(dir).status();
    EXPECT_FALSE(st.ok());
    EXPECT_TRUE(Contains(st, name)) << st.message();
    EXPECT_TRUE(Contains(st, "out of range")) << st.message();
  }
}

// ---------------- COLMAP ----------------

template <typename T>
void Put(std::string* out, T v) {
  out->append(reinterpret_cast<const char*>(&v), sizeof(T));
}

void WriteModel(const fs::path& dir, const std::string& cams, const std::string& imgs, const std::string& pts) {
  fs::create_directories(dir);
  WriteText(dir / "cameras.bin", cams);
  WriteText(dir / "images.bin", imgs);
  WriteText(dir / "points3D.bin", pts);
}

std::string OneCamera(int32_t model_id, uint64_t width) {
  std::string c;
  Put<uint64_t>(&c, 1);
  Put<uint32_t>(&c, 1);
  Put<int32_t>(&c, model_id);
  Put<uint64_t>(&c, width);
  Put<uint64_t>(&c, 480);
  for (double v : {500.0, 500.0, 320.0, 240.0}) Put<double>(&c, v);
  return c;
}

std::string Count(uint64_t n) {
  std::string s;
  Put<uint64_t>(&s, n);
  return s;
}

TEST(BoundedColmap, BinaryCountsAndValuesAreChecked) {
  const fs::path root = ScratchDir();
  // Counts far beyond the file: an error before allocating.
  WriteModel(root / "a", Count(uint64_t{1} << 40), Count(0), Count(0));
  Status st = ReadColmapModel(root / "a").status();
  EXPECT_ERROR_AT(st, "cameras.bin", 0);
  EXPECT_TRUE(Contains(st, "number of cameras 1099511627776 does not fit")) << st.message();

  std::string img;
  Put<uint64_t>(&img, 1);
  Put<uint32_t>(&img, 1);
  for (double v : {1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0}) Put<double>(&img, v);
  Put<uint32_t>(&img, 1);
  img += "a.png";
  img.push_back('\0');
  const std::string img_head = img;
  Put<uint64_t>(&img, uint64_t{1} << 60);  // number of 2D points
  WriteModel(root / "b", OneCamera(1, 640), img, Count(0));
  st = ReadColmapModel(root / "b").status();
  EXPECT_ERROR_AT(st, "images.bin", 0);
  EXPECT_TRUE(Contains(st, "number of 2D points")) << st.message();

  std::string pt;
  Put<uint64_t>(&pt, 1);
  Put<uint64_t>(&pt, 7);
  for (double v : {0.0, 0.0, 0.0}) Put<double>(&pt, v);
  pt.append(3, '\0');
  Put<double>(&pt, 0.5);
  Put<uint64_t>(&pt, uint64_t{1} << 62);  // track length
  std::string no_points = img_head;
  Put<uint64_t>(&no_points, 0);
  WriteModel(root / "c", OneCamera(1, 640), no_points, pt);
  st = ReadColmapModel(root / "c").status();
  EXPECT_ERROR_AT(st, "points3D.bin", 0);
  EXPECT_TRUE(Contains(st, "track length")) << st.message();

  WriteModel(root / "d", OneCamera(99, 640), Count(0), Count(0));
  st = ReadColmapModel(root / "d").status();
  EXPECT_TRUE(Contains(st, "unknown camera model id 99")) << st.message();
  WriteModel(root / "e", OneCamera(1, 0), Count(0), Count(0));
  EXPECT_TRUE(Contains(ReadColmapModel(root / "e").status(), "width and height must be > 0"));

  // A NaN translation is rejected as in images.txt.
  std::string nan_img;
  Put<uint64_t>(&nan_img, 1);
  Put<uint32_t>(&nan_img, 1);
  for (double v : {1.0, 0.0, 0.0, 0.0, std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0}) Put<double>(&nan_img, v);
  Put<uint32_t>(&nan_img, 1);
  nan_img += "a.png";
  nan_img.push_back('\0');
  Put<uint64_t>(&nan_img, 0);
  WriteModel(root / "f", OneCamera(1, 640), nan_img, Count(0));
  st = ReadColmapModel(root / "f").status();
  EXPECT_ERROR_AT(st, "images.bin", 0);
  EXPECT_TRUE(Contains(st, "tvec is not finite")) << st.message();

  // The valid model of the same pieces reads.
  WriteModel(root / "g", OneCamera(1, 640), no_points, Count(0));
  auto ok = ReadColmapModel(root / "g");
  ASSERT_TRUE(ok.ok()) << ok.status().ToString();
  EXPECT_EQ(ok->images.at(1).name, "a.png");
}

TEST(BoundedColmap, TextLinesAreChecked) {
  const fs::path dir = ScratchDir() / "t";
  fs::create_directories(dir);
  std::string many = "1 PINHOLE 640 480";
  for (int i = 0; i < 100; ++i) many += " 1";
  WriteText(dir / "cameras.txt", "# c\n" + many + "\n");
  WriteText(dir / "images.txt", "");
  WriteText(dir / "points3D.txt", "");
  Status st = ReadColmapModel(dir).status();
  EXPECT_ERROR_AT(st, "cameras.txt", 2);
  EXPECT_TRUE(Contains(st, "found 100")) << st.message();

  WriteText(dir / "cameras.txt", "1 PINHOLE 640 480 500 500 320 240\n");
  WriteText(dir / "images.txt", "1 1 0 0 0 0 0 0 1 my image.png\n1 2 -1 3 4\n");
  st = ReadColmapModel(dir).status();
  EXPECT_ERROR_AT(st, "images.txt", 2);
  WriteText(dir / "images.txt", "1 1 0 0 0 0 0 0 1 my  image.png\n1 2 -1 3 4 99999999999999999999\n");
  st = ReadColmapModel(dir).status();
  EXPECT_ERROR_AT(st, "images.txt", 2);
  EXPECT_TRUE(Contains(st, "bad 2D point 1")) << st.message();
  WriteText(dir / "images.txt", "1 1 0 0 0 0 0 0 1 my  image.png\n1 2 -1 3 4 7\n");
  WriteText(dir / "points3D.txt", "7 0 0 0 1 2 3 0.5 1 0 1 1e3\n");
  st = ReadColmapModel(dir).status();
  EXPECT_ERROR_AT(st, "points3D.txt", 1);
  EXPECT_TRUE(Contains(st, "bad track element 1")) << st.message();
  WriteText(dir / "points3D.txt", "7 0 0 0 1 2 3 0.5 1 0 1 1\n");
  auto ok = ReadColmapModel(dir);
  ASSERT_TRUE(ok.ok()) << ok.status().ToString();
  EXPECT_EQ(ok->images.at(1).name, "my image.png");
  EXPECT_EQ(ok->images.at(1).points2d.size(), 2u);
  EXPECT_EQ(ok->points3d.at(7).track.size(), 2u);
}

// ---------------- IMU, calibration, labels ----------------

TEST(BoundedImu, StampOverflowAndFieldCountsAreErrors) {
  const fs::path dir = ScratchDir();
  const std::string h = "#timestamp [ns],w_x,w_y,w_z,a_x,a_y,a_z\n";
  WriteText(dir / "big.csv", h + "1,0,0,0,0,0,9.8\n99999999999999999999,0,0,0,0,0,9.8\n");
  EXPECT_ERROR_AT(ReadImuCsv(dir / "big.csv").status(), "big.csv", 3);
  WriteText(dir / "comma.csv", h + "1,0,0,0,0,0,9.8,\n");  // a trailing comma is an eighth field, as before
  const Status st = ReadImuCsv(dir / "comma.csv").status();
  EXPECT_ERROR_AT(st, "comma.csv", 2);
  EXPECT_TRUE(Contains(st, "found 8")) << st.message();
  std::string wide = "1";
  for (int i = 0; i < 100000; ++i) wide += ",0";
  WriteText(dir / "wide.csv", h + wide + "\n");
  EXPECT_TRUE(Contains(ReadImuCsv(dir / "wide.csv").status(), "found 100001"));
  WriteText(dir / "sub.csv", h + "1,1e-310,0,0,0,0,9.8\n");
  auto sub = ReadImuCsv(dir / "sub.csv");
  ASSERT_TRUE(sub.ok()) << sub.status().ToString();
  EXPECT_EQ((*sub)[0].gyro_rad_s.x(), 1e-310);
}

TEST(BoundedCalibration, OversizedFilesAndOutOfRangeSizesAreErrors) {
  const fs::path dir = ScratchDir();
  WriteText(dir / "huge.yaml", "camera:\n  model: pinhole\n" + std::string(2 << 20, '#') + "\n");
  const Status st = ReadCalibrationYaml(dir / "huge.yaml").status();
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(Contains(st, "huge.yaml")) << st.message();
  WriteText(dir / "res.yaml",
            "sensor_type: camera\nintrinsics: [500, 500, 320, 240]\nresolution: [1e300, 480]\n"
            "T_BS: {rows: 4, cols: 4, data: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]}\n");
  EXPECT_ERROR_AT(ReadEurocCameraYaml(dir / "res.yaml").status(), "res.yaml", 3);
  WriteText(dir / "neg.yaml",
            "camera: {model: pinhole, width: -1e300, height: 480, fx: 500, fy: 500, cx: 320, cy: 240}\n");
  EXPECT_ERROR_AT(ReadCalibrationYaml(dir / "neg.yaml").status(), "neg.yaml", 1);
}

TEST(BoundedLabels, LabelCsvChecksFieldsDuplicatesAndRanges) {
  auto st = LabelSet::ParseCsv("id,name,r,g,b\n0,a,1,2,3\n1,b,1,2,3," + std::string(100000, ',') + "\n", "l.csv");
  EXPECT_ERROR_AT(st.status(), "l.csv", 3);
  EXPECT_TRUE(Contains(st.status(), "found 100006")) << st.status().message();
  EXPECT_ERROR_AT(LabelSet::ParseCsv("0,a,1,2,3\n0,b,1,2,3\n", "l.csv").status(), "l.csv", 2);
  EXPECT_ERROR_AT(LabelSet::ParseCsv("0,a,1,2,3\n1,a,1,2,3\n", "l.csv").status(), "l.csv", 2);
  EXPECT_ERROR_AT(LabelSet::ParseCsv("99999999999999999999,a,1,2,3\n", "l.csv").status(), "l.csv", 1);
  // Every id once: 65536 labels read in linear time.
  std::string all = "id,name,r,g,b\n";
  for (int i = 0; i <= 65535; ++i) all += std::to_string(i) + ",n" + std::to_string(i) + ",1,2,3\n";
  auto set = LabelSet::ParseCsv(all, "all.csv");
  ASSERT_TRUE(set.ok()) << set.status().ToString();
  EXPECT_EQ(set->size(), 65536u);
  EXPECT_EQ(set->FindById(65535)->name, "n65535");
}

}  // namespace
}  // namespace semslam::io
