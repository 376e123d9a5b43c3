#include "semslam/io/ply.h"

#include <cstring>
#include <random>

#include <gtest/gtest.h>

#include "semslam/core/file_util.h"
#include "test_paths.h"
#include "test_util.h"

namespace semslam::io {
namespace {
namespace fs = std::filesystem;
using semslam::testing::CountFiles;
using semslam::testing::ScratchDir;
using semslam::testing::WriteText;

Mesh RandomMesh(size_t nv, size_t nf, bool all_attributes, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-10, 10);
  std::uniform_int_distribution<int> b(0, 255);
  Mesh m;
  for (size_t i = 0; i < nv; ++i) {
    m.vertices.emplace_back(u(rng), u(rng), u(rng) * 1e-3f);
    if (all_attributes) {
      m.normals.emplace_back(Eigen::Vector3f(u(rng), u(rng), u(rng)).normalized());
      m.colors.push_back({static_cast<uint8_t>(b(rng)), static_cast<uint8_t>(b(rng)), static_cast<uint8_t>(b(rng))});
      m.labels.push_back(static_cast<uint16_t>(b(rng) * 250));
      m.instances.push_back(static_cast<uint32_t>(b(rng)) * 16777259u);
      m.confidences.push_back(static_cast<float>(b(rng)) / 255.0f);
    }
  }
  std::uniform_int_distribution<uint32_t> vi(0, static_cast<uint32_t>(nv - 1));
  for (size_t f = 0; f < nf; ++f) {
    m.faces.push_back({vi(rng), vi(rng), vi(rng)});
    if (all_attributes) m.face_labels.push_back(static_cast<uint16_t>(f * 7));
  }
  return m;
}

void ExpectSame(const Mesh& a, const Mesh& b) {
  EXPECT_EQ(a.vertices, b.vertices);
  EXPECT_EQ(a.normals, b.normals);
  EXPECT_EQ(a.colors, b.colors);
  EXPECT_EQ(a.labels, b.labels);
  EXPECT_EQ(a.instances, b.instances);
  EXPECT_EQ(a.confidences, b.confidences);
  EXPECT_EQ(a.faces, b.faces);
  EXPECT_EQ(a.face_labels, b.face_labels);
}

TEST(Ply, RoundTripBinaryAndAsciiIsExact) {
  const fs::path dir = ScratchDir();
  for (bool all : {true, false}) {
    for (size_t nf : {size_t{0}, size_t{40}}) {
      const Mesh mesh = RandomMesh(25, nf, all, 7 + static_cast<unsigned>(nf));
      for (auto enc : {PlyEncoding::kBinaryLittleEndian, PlyEncoding::kAscii}) {
        const fs::path p = dir / "m.ply";
        PlyWriteOptions o;
        o.encoding = enc;
        ASSERT_TRUE(WritePly(p, mesh, o).ok());
        auto back = ReadPly(p);
        ASSERT_TRUE(back.ok()) << back.status().ToString();
        ExpectSame(mesh, *back);
      }
    }
  }
}

TEST(Ply, LineSetWritesEdgesAndReadsBackItsVertices) {
  const fs::path dir = ScratchDir();
  const Mesh mesh = RandomMesh(8, 0, true, 3);
  const std::vector<std::array<uint32_t, 2>> edges = {{0, 1}, {1, 2}, {7, 0}};
  for (auto enc : {PlyEncoding::kBinaryLittleEndian, PlyEncoding::kAscii}) {
    PlyWriteOptions o;
    o.encoding = enc;
    ASSERT_TRUE(WritePlyLineSet(dir / "l.ply", mesh, edges, o).ok());
    auto text = ReadFileToString(dir / "l.ply");
    ASSERT_TRUE(text.ok());
    EXPECT_NE(text->find("element edge 3\nproperty int vertex1\nproperty int vertex2\nend_header\n"),
              std::string::npos);
    if (enc == PlyEncoding::kAscii) {
      EXPECT_NE(text->find("\n0 1\n1 2\n7 0\n"), std::string::npos);
    }
    auto back = ReadPly(dir / "l.ply");
    ASSERT_TRUE(back.ok()) << back.status().ToString();
    ExpectSame(mesh, *back);
  }
  const Status bad = WritePlyLineSet(dir / "bad.ply", mesh, {{0, 8}});
  EXPECT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("edge 0"), std::string::npos) << bad.message();
  EXPECT_FALSE(fs::exists(dir / "bad.ply"));
}

TEST(Ply, HeaderIsStandard) {
  const fs::path dir = ScratchDir();
  ASSERT_TRUE(WritePly(dir / "m.ply", RandomMesh(3, 1, true, 1)).ok());
  const std::string text = *ReadFileToString(dir / "m.ply");
  const std::string header = text.substr(0, text.find("end_header\n") + 11);
  EXPECT_EQ(header,
            "ply\nformat binary_little_endian 1.0\ncomment semslam\nelement vertex 3\n"
            "property float x\nproperty float y\nproperty float z\n"
            "property float nx\nproperty float ny\nproperty float nz\n"
            "property uchar red\nproperty uchar green\nproperty uchar blue\n"
            "property ushort label\nproperty uint instance\nproperty float confidence\n"
            "element face 1\nproperty list uchar int vertex_indices\nproperty ushort label\nend_header\n");
  // Body size: 3 * (12 + 12 + 3 + 2 + 4 + 4) + 1 * (1 + 12 + 2).
  EXPECT_EQ(text.size() - header.size(), 3u * 37u + 15u);
}

// A hand-written big-endian file with double coordinates, uint indices, an int count, a quad, an
// alpha channel, unknown properties (scalar and list) and an unknown element.
class PlyBigEndian : public ::testing::TestWithParam<bool> {};

TEST_P(PlyBigEndian, ReadsDoublesQuadsAndSkipsUnknown) {
  const bool junk_list = GetParam();  // a list property in the vertex element (slow path) or not
  const fs::path dir = ScratchDir();
  std::string s =
      "ply\r\nformat binary_big_endian 1.0\r\ncomment hand made\r\nelement vertex 4\r\n"
      "property double x\r\nproperty double y\r\nproperty double z\r\nproperty short unknown_short\r\n"
      "property uchar diffuse_red\r\nproperty uchar diffuse_green\r\nproperty uchar diffuse_blue\r\n"
      "property uchar alpha\r\nproperty int label\r\n" +
      std::string(junk_list ? "property list uchar float junk\r\n" : "") +
      "element face 1\r\nproperty list int uint vertex_indices\r\nproperty uchar label\r\n"
      "element camera 2\r\nproperty float view\r\nproperty double other\r\nend_header\r\n";
  auto be = [&](const void* p, size_t n) {
    const char* c = static_cast<const char*>(p);
    for (size_t i = 0; i < n; ++i) s.push_back(c[n - 1 - i]);  // host is little-endian here
  };
  for (int i = 0; i < 4; ++i) {
    const double xyz[3] = {i + 0.25, -i * 1.5, 1e-3 * i};
    for (double v : xyz) be(&v, 8);
    const int16_t us = -5;
    be(&us, 2);
    s.push_back(static_cast<char>(10 * i));
    s.push_back(static_cast<char>(20 * i));
    s.push_back(static_cast<char>(30 * i));
    s.push_back(static_cast<char>(255));
    const int32_t label = 1000 + i;
    be(&label, 4);
    if (junk_list) {
      s.push_back(static_cast<char>(2));
      const float junk[2] = {1.f, 2.f};
      be(&junk[0], 4);
      be(&junk[1], 4);
    }
  }
  const int32_t four = 4;
  be(&four, 4);
  for (uint32_t idx : {0u, 1u, 2u, 3u}) be(&idx, 4);
  s.push_back(static_cast<char>(9));
  s.append(2 * (4 + 8), '\0');
  WriteText(dir / "be.ply", s);
  auto m = ReadPly(dir / "be.ply");
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  ASSERT_EQ(m->num_vertices(), 4u);
  EXPECT_EQ(m->vertices[3], Eigen::Vector3f(3.25f, -4.5f, 0.003f));
  ASSERT_TRUE(m->has_colors());
  EXPECT_EQ(m->colors[2], (std::array<uint8_t, 3>{20, 40, 60}));
  ASSERT_TRUE(m->has_labels());
  EXPECT_EQ(m->labels[1], 1001);
  EXPECT_FALSE(m->has_normals());
  ASSERT_EQ(m->num_faces(), 2u);  // quad as a fan
  EXPECT_EQ(m->faces[0], (std::array<uint32_t, 3>{0, 1, 2}));
  EXPECT_EQ(m->faces[1], (std::array<uint32_t, 3>{0, 2, 3}));
  EXPECT_EQ(m->face_labels, (std::vector<uint16_t>{9, 9}));
  // Truncating the trailing unknown element is still an error.
  WriteText(dir / "be_cut.ply", s.substr(0, s.size() - 1));
  EXPECT_ERROR_AT(ReadPly(dir / "be_cut.ply").status(), "be_cut.ply", 0);
  // Cut inside the vertices.
  WriteText(dir / "be_cut2.ply", s.substr(0, s.find("end_header") + 40));
  EXPECT_ERROR_AT(ReadPly(dir / "be_cut2.ply").status(), "be_cut2.ply", 0);
}

INSTANTIATE_TEST_SUITE_P(VertexLayouts, PlyBigEndian, ::testing::Bool());

TEST(Ply, ReadsAsciiWithIntCountsAndComments) {
  const fs::path dir = ScratchDir();
  WriteText(dir / "a.ply",
            "ply\nformat ascii 1.0\ncomment x\nobj_info y\nelement vertex 3\nproperty float x\nproperty float y\n"
            "property float z\nproperty float nx\nproperty float ny\nproperty float nz\nproperty uint instance\n"
            "property float confidence\nproperty uint8 extra\n"
            "element face 1\nproperty list uint8 int32 vertex_indices\nend_header\n"
            "0 0 0  0 0 1  5 0.5 1\n1 0 0\t0 0 1 6 0.25 2\n\n0 1 0 0 0 1 7 1 3\n3 0 1 2\n");
  auto m = ReadPly(dir / "a.ply");
  ASSERT_TRUE(m.ok()) << m.status().ToString();
  ASSERT_EQ(m->num_vertices(), 3u);
  EXPECT_EQ(m->instances, (std::vector<uint32_t>{5, 6, 7}));
  EXPECT_EQ(m->confidences, (std::vector<float>{0.5f, 0.25f, 1.f}));
  EXPECT_EQ(m->normals[1], Eigen::Vector3f(0, 0, 1));
  EXPECT_EQ(m->num_faces(), 1u);
  EXPECT_FALSE(m->has_face_labels());
}

TEST(Ply, TruncatedAndMalformedFilesAreErrors) {
  const fs::path dir = ScratchDir();
  const Mesh mesh = RandomMesh(20, 30, true, 3);
  ASSERT_TRUE(WritePly(dir / "b.ply", mesh).ok());
  const std::string bin = *ReadFileToString(dir / "b.ply");
  for (size_t cut : {bin.size() - 1, bin.size() - 20, bin.size() / 2, bin.find("end_header") + 11}) {
    WriteText(dir / "b_cut.ply", bin.substr(0, cut));
    auto r = ReadPly(dir / "b_cut.ply");
    ASSERT_FALSE(r.ok()) << cut;
    EXPECT_ERROR_AT(r.status(), "b_cut.ply", 0);
    EXPECT_NE(r.status().message().find("truncated"), std::string::npos) << r.status().message();
  }
  WriteText(dir / "h_cut.ply", bin.substr(0, bin.find("end_header")));
  EXPECT_ERROR_AT(ReadPly(dir / "h_cut.ply").status(), "h_cut.ply", 0);

  PlyWriteOptions ao;
  ao.encoding = PlyEncoding::kAscii;
  ASSERT_TRUE(WritePly(dir / "a.ply", mesh, ao).ok());
  const std::string asc = *ReadFileToString(dir / "a.ply");
  // Header has 20 lines; vertex k is on line 21 + k; face f on line 41 + f.
  const size_t last_nl = asc.rfind('\n', asc.size() - 2);
  WriteText(dir / "a_cut.ply", asc.substr(0, last_nl + 1));                    // last face line missing
  EXPECT_ERROR_AT(ReadPly(dir / "a_cut.ply").status(), "a_cut.ply", 41 + 29);  // the missing line
  WriteText(dir / "a_short.ply", asc.substr(0, asc.rfind(' ')) + "\n");        // last face line lacks its label
  EXPECT_ERROR_AT(ReadPly(dir / "a_short.ply").status(), "a_short.ply", 41 + 29);

  WriteText(dir / "idx.ply",
            "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
            "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
            "0 0 0\n3 0 0 5\n");
  EXPECT_ERROR_AT(ReadPly(dir / "idx.ply").status(), "idx.ply", 11);
  WriteText(dir / "word.ply",
            "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
            "property float z\nend_header\n0 zero 0\n");
  EXPECT_ERROR_AT(ReadPly(dir / "word.ply").status(), "word.ply", 8);
  WriteText(dir / "nan.ply",
            "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
            "property float z\nend_header\n0 nan 0\n");
  EXPECT_FALSE(ReadPly(dir / "nan.ply").ok());
  WriteText(dir / "type.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\nend_header\n");
  EXPECT_ERROR_AT(ReadPly(dir / "type.ply").status(), "type.ply", 4);
  WriteText(dir / "notply.ply", "solid stl\n");
  EXPECT_ERROR_AT(ReadPly(dir / "notply.ply").status(), "notply.ply", 1);
  EXPECT_EQ(ReadPly(dir / "missing.ply").status().code(), StatusCode::kNotFound);
}

// The same faces written as ASCII and as binary little-endian: polygons become the same triangle
// fans with their labels, and every bad face is rejected with the same message (ASCII adds the line).
std::string FacesPly(bool ascii, const std::vector<std::vector<int32_t>>& faces, const std::vector<int>& labels) {
  std::string s = std::string("ply\nformat ") + (ascii ? "ascii" : "binary_little_endian") +
                  " 1.0\nelement vertex 5\nproperty float x\nproperty float y\nproperty float z\n"
                  "element face " +
                  std::to_string(faces.size()) +
                  "\nproperty list uchar int vertex_indices\nproperty ushort label\nend_header\n";
  for (int i = 0; i < 5; ++i) {
    const float xyz[3] = {static_cast<float>(i), static_cast<float>(i * i), 1.f};
    if (ascii) {
      s += std::to_string(i) + " " + std::to_string(i * i) + " 1\n";
    } else {
      s.append(reinterpret_cast<const char*>(xyz), sizeof(xyz));
    }
  }
  for (size_t f = 0; f < faces.size(); ++f) {
    const uint16_t label = static_cast<uint16_t>(labels[f]);
    if (ascii) {
      s += std::to_string(faces[f].size());
      for (int32_t v : faces[f]) s += " " + std::to_string(v);
      s += " " + std::to_string(labels[f]) + "\n";
    } else {
      s.push_back(static_cast<char>(faces[f].size()));
      s.append(reinterpret_cast<const char*>(faces[f].data()), faces[f].size() * 4);
      s.append(reinterpret_cast<const char*>(&label), 2);
    }
  }
  return s;
}

TEST(Ply, FacesAreCheckedAndTriangulatedAlikeInAsciiAndBinary) {
  const fs::path dir = ScratchDir();
  for (bool ascii : {true, false}) {
    SCOPED_TRACE(ascii ? "ascii" : "binary");
    WriteText(dir / "ok.ply", FacesPly(ascii, {{0, 1, 2, 3, 4}, {}, {4, 3, 2}}, {7, 8, 9}));
    auto m = ReadPly(dir / "ok.ply");
    ASSERT_TRUE(m.ok()) << m.status().ToString();
    EXPECT_EQ(m->faces, (std::vector<std::array<uint32_t, 3>>{{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {4, 3, 2}}));
    EXPECT_EQ(m->face_labels, (std::vector<uint16_t>{7, 7, 7, 9}));  // the empty polygon adds nothing

    const std::string line = ascii ? "ok.ply:17: " : "ok.ply: ";  // face 1 is on line 17
    struct Bad {
      std::vector<std::vector<int32_t>> faces;
      std::string message;
    };
    for (const Bad& bad : {Bad{{{0, 1, 2}, {0, 5, 1}}, "face 1 refers to vertex 5 but there are 5 vertices"},
                           Bad{{{0, 1, 2}, {0, -1, 1}}, "face 1 refers to vertex -1 but there are 5 vertices"},
                           Bad{{{0, 1, 2}, {3, 4}}, "face 1 has 2 vertices (need >= 3)"}}) {
      WriteText(dir / "ok.ply", FacesPly(ascii, bad.faces, {1, 1}));
      const Status st = ReadPly(dir / "ok.ply").status();
      EXPECT_FALSE(st.ok());
      EXPECT_NE(st.message().find(line + bad.message), std::string::npos) << st.message();
    }
  }
}

TEST(Ply, InvalidMeshIsNotWritten) {
  const fs::path dir = ScratchDir();
  Mesh bad = RandomMesh(5, 2, false, 2);
  bad.faces.push_back({0, 1, 5});  // index out of range
  EXPECT_FALSE(WritePly(dir / "bad.ply", bad).ok());
  Mesh bad2 = RandomMesh(5, 0, false, 2);
  bad2.labels = {1, 2};  // wrong attribute size
  EXPECT_FALSE(WritePly(dir / "bad2.ply", bad2).ok());
  EXPECT_EQ(CountFiles(dir), 0u);
}

}  // namespace
}  // namespace semslam::io
