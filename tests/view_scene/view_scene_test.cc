// view_scene end to end: the page's files and errors, and (with Debian's chromium installed) the
// page rendered headless from file://: it loads with no console error, the canvas shows the mesh,
// and hiding a class removes exactly that class's colour from the image.
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "semslam/core/file_util.h"
#include "semslam/io/image_io.h"
#include "semslam/io/ply.h"
#include "test_paths.h"

namespace semslam {
namespace {
namespace fs = std::filesystem;

std::string Tool() { return (testing::BinDir() / "view_scene").string(); }
fs::path Bundle() { return testing::BinDir() / "view_scene_web" / "viewer.js"; }

#define SEMSLAM_REQUIRE_BUNDLE()                                                                       \
  if (!fs::exists(Bundle()))                                                                           \
  GTEST_SKIP() << "viewer bundle " << Bundle().string()                                                \
               << " was not built (needs node and `npm ci` in tools/view_scene/web before cmake)"

// A horizontal 1 m x 1 m grid (z = 0): class 1 ("floor", red) for x < 0, class 2 ("wall", blue) else.
Mesh TwoClassPlane(int n) {
  Mesh m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const float x = -0.5f + static_cast<float>(i) / n, y = -0.5f + static_cast<float>(j) / n;
      m.vertices.emplace_back(x, y, 0.0f);
      m.colors.push_back({128, 128, 128});
      m.labels.push_back(i < n / 2 ? 1 : 2);
      m.confidences.push_back(0.5f);
      m.instances.push_back(i < n / 2 ? 3 : 4);
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const uint32_t a = j * (n + 1) + i, b = a + 1, c = a + n + 2, d = a + n + 1;
      m.faces.push_back({a, b, c});
      m.faces.push_back({a, c, d});
    }
  return m;
}

fs::path WriteScene(const fs::path& dir) {
  fs::create_directories(dir / "rec");
  EXPECT_TRUE(io::WritePly(dir / "rec" / "mesh.ply", TwoClassPlane(40)).ok());
  EXPECT_TRUE(AtomicWriteString(dir / "rec" / "labels.csv", "id,name,r,g,b\n1,floor,220,0,0\n2,wall,0,0,220\n").ok());
  return dir / "rec" / "mesh.ply";
}

TEST(ViewScene, WritesAnOfflinePageWithTheDecimatedMesh) {
  SEMSLAM_REQUIRE_BUNDLE();
  const fs::path dir = testing::ScratchDir();
  const fs::path mesh = WriteScene(dir);
  std::string out;
  ASSERT_EQ(testing::RunCommand(Tool() + " --quiet --max_faces 800 --mesh " + mesh.string() + " --out " +
                                    (dir / "view").string(), &out), 0) << out;
  for (const char* f : {"index.html", "viewer.js", "scene.js", "run.json"}) EXPECT_TRUE(fs::exists(dir / "view" / f)) << f;
  const auto html = ReadFileToString(dir / "view" / "index.html");
  ASSERT_TRUE(html.ok());
  EXPECT_EQ(html->find("http"), std::string::npos);  // nothing from the network
  const auto run = nlohmann::json::parse(*ReadFileToString(dir / "view" / "run.json"));
  EXPECT_EQ(run["results"]["mesh_faces"].get<size_t>(), 3200u);
  EXPECT_LE(run["results"]["shown_faces"].get<size_t>(), 800u);
  const auto scene = ReadFileToString(dir / "view" / "scene.js");
  ASSERT_TRUE(scene.ok());
  EXPECT_NE(scene->find("\"name\":\"floor\""), std::string::npos);
  // A second run replaces the output set (atomic --out).
  ASSERT_EQ(testing::RunCommand(Tool() + " --quiet --mesh " + mesh.string() + " --out " + (dir / "view").string(), &out), 0)
      << out;
  const auto run2 = nlohmann::json::parse(*ReadFileToString(dir / "view" / "run.json"));
  EXPECT_EQ(run2["results"]["shown_faces"].get<size_t>(), 3200u);
  EXPECT_EQ(run2["results"]["moving_faces"].get<size_t>(), 0u);  // 3200 faces: under the default 20000
  EXPECT_EQ(ReadFileToString(dir / "view" / "scene.js")->find("moving_mesh"), std::string::npos);
}

// --moving_faces: a coarser stand-in for a moving camera, to its budget although (unlike the
// shown mesh) it crosses the label boundary; 0 leaves it out.
TEST(ViewScene, WritesTheMovingCameraMeshToItsBudget) {
  SEMSLAM_REQUIRE_BUNDLE();
  const fs::path dir = testing::ScratchDir();
  const fs::path mesh = WriteScene(dir);
  std::string out;
  ASSERT_EQ(testing::RunCommand(Tool() + " --quiet --moving_faces 300 --mesh " + mesh.string() + " --out " +
                                    (dir / "view").string(), &out), 0) << out;
  const auto run = nlohmann::json::parse(*ReadFileToString(dir / "view" / "run.json"));
  EXPECT_EQ(run["results"]["shown_faces"].get<size_t>(), 3200u);
  EXPECT_LE(run["results"]["moving_faces"].get<size_t>(), 300u);
  EXPECT_GT(run["results"]["moving_faces"].get<size_t>(), 270u);
  EXPECT_EQ(run["options"]["moving_faces"].get<size_t>(), 300u);
  EXPECT_NE(ReadFileToString(dir / "view" / "scene.js")->find("\"moving_mesh\""), std::string::npos);
}

TEST(ViewScene, BadInputsAreErrorsNamingTheFile) {
  const fs::path dir = testing::ScratchDir();
  std::string out;
  EXPECT_NE(testing::RunCommand(Tool() + " --mesh " + (dir / "none.ply").string() + " --out " + (dir / "v").string(),
                                &out), 0);
  if (fs::exists(Bundle())) {
    EXPECT_NE(out.find("none.ply"), std::string::npos) << out;
  }
  EXPECT_FALSE(fs::exists(dir / "v" / "index.html"));
  EXPECT_NE(testing::RunCommand(Tool() + " --out " + (dir / "v").string(), &out), 0);  // --mesh is required
  EXPECT_NE(testing::RunCommand(Tool() + " --mesh x.ply --bundle " + (dir / "nothere.js").string() + " --out " +
                                    (dir / "v").string(), &out), 0);
  EXPECT_NE(out.find("nothere.js"), std::string::npos) << out;
}

std::string Chromium() {
  for (const char* p : {"/usr/bin/chromium", "/usr/bin/chromium-browser"})
    if (fs::exists(p)) return p;
  return "";
}

struct Shares {
  double foreground = 0.0, red = 0.0, blue = 0.0;
};

// The top view of the 1 m plane covers about 0.31 of the view (1 / 1.56 of its height, 1 / 2.07 of its width).
// Renders the page headless (software WebGL) into `png`; counts the 3D view's pixels (the page's
// left 400 x 300: the side panel is 260 px wide, the info bar 24 px high).
Shares Screenshot(const std::string& url, const fs::path& png, std::string* log) {
  const std::string cmd = fmt::format(
      "{} --headless --no-sandbox --disable-gpu-sandbox --use-angle=swiftshader --enable-unsafe-swiftshader "
      "--no-first-run --hide-scrollbars --window-size=660,324 --virtual-time-budget=4000 --enable-logging=stderr "
      "--screenshot={} '{}'", Chromium(), png.string(), url);
  testing::RunCommand(cmd, log);
  Shares s;
  const auto img = io::ReadColorImage(png);
  EXPECT_TRUE(img.ok()) << *log;
  if (!img.ok()) return s;
  size_t fg = 0, red = 0, blue = 0, total = 0;
  for (int y = 0; y < std::min(300, img->height()); ++y)
    for (int x = 0; x < std::min(400, img->width()); ++x, ++total) {
      const uint8_t* p = img->row(y) + 3 * x;
      if (std::abs(p[0] - 32) + std::abs(p[1] - 32) + std::abs(p[2] - 32) > 24) ++fg;
      if (p[0] > 100 && p[2] < 60) ++red;
      if (p[2] > 100 && p[0] < 60) ++blue;
    }
  s.foreground = static_cast<double>(fg) / total;
  s.red = static_cast<double>(red) / total;
  s.blue = static_cast<double>(blue) / total;
  return s;
}

TEST(ViewScene, HeadlessChromiumRendersTheMeshAndHidesAClass) {
  SEMSLAM_REQUIRE_BUNDLE();
  if (Chromium().empty()) GTEST_SKIP() << "chromium is not installed (Debian package chromium)";
  const fs::path dir = testing::ScratchDir();
  const fs::path mesh = WriteScene(dir);
  std::string out;
  ASSERT_EQ(testing::RunCommand(Tool() + " --quiet --mesh " + mesh.string() + " --out " + (dir / "view").string(), &out), 0)
      << out;
  const std::string url = "file://" + fs::absolute(dir / "view" / "index.html").string();
  std::string log;
  const Shares all = Screenshot(url + "#mode=class&preset=top", dir / "all.png", &log);
  EXPECT_EQ(log.find("Uncaught"), std::string::npos) << log;
  EXPECT_EQ(log.find("view_scene: error"), std::string::npos) << log;
  EXPECT_EQ(log.find(":CONSOLE"), std::string::npos) << log;  // the page logs nothing when all is well
  EXPECT_GT(all.foreground, 0.25) << log;
  EXPECT_GT(all.red, 0.1);
  EXPECT_GT(all.blue, 0.1);
  const Shares hidden = Screenshot(url + "#mode=class&preset=top&hide=1", dir / "hidden.png", &log);
  EXPECT_LT(hidden.red, 0.001) << log;             // class 1 is gone
  EXPECT_GT(hidden.blue, 0.8 * all.blue) << log;   // class 2 stays
}

// While the camera moves the page draws the stand-in: with #moving it shows the class colours and
// hides a class as the full mesh does (its label-mixing faces go with their first vertex's class).
TEST(ViewScene, HeadlessChromiumDrawsTheMovingCameraMeshWithItsClasses) {
  SEMSLAM_REQUIRE_BUNDLE();
  if (Chromium().empty()) GTEST_SKIP() << "chromium is not installed (Debian package chromium)";
  const fs::path dir = testing::ScratchDir();
  const fs::path mesh = WriteScene(dir);
  std::string out;
  ASSERT_EQ(testing::RunCommand(Tool() + " --quiet --moving_faces 400 --mesh " + mesh.string() + " --out " +
                                    (dir / "view").string(), &out), 0) << out;
  const std::string url = "file://" + fs::absolute(dir / "view" / "index.html").string();
  std::string log;
  const Shares all = Screenshot(url + "#mode=class&preset=top&moving", dir / "all.png", &log);
  EXPECT_EQ(log.find(":CONSOLE"), std::string::npos) << log;
  EXPECT_GT(all.foreground, 0.25) << log;
  EXPECT_GT(all.red, 0.1);
  EXPECT_GT(all.blue, 0.1);
  const Shares hidden = Screenshot(url + "#mode=class&preset=top&moving&hide=1", dir / "hidden.png", &log);
  std::printf("moving mesh: red %.4f -> %.4f with class 1 hidden, blue %.4f -> %.4f\n", all.red, hidden.red,
              all.blue, hidden.blue);
  EXPECT_LT(hidden.red, 0.05 * all.red) << log;
  EXPECT_GT(hidden.blue, 0.8 * all.blue) << log;
}

// Error colouring from an eval_completeness folder: samples on the class-1 half at 0 m from GT,
// on the class-2 half at 0.05 m (= --error_max_m): blue left, red right, as the numbers say.
TEST(ViewScene, HeadlessChromiumColoursByEvalError) {
  SEMSLAM_REQUIRE_BUNDLE();
  if (Chromium().empty()) GTEST_SKIP() << "chromium is not installed (Debian package chromium)";
  const fs::path dir = testing::ScratchDir();
  const fs::path mesh = WriteScene(dir);
  PointCloud samples = TwoClassPlane(40);
  samples.faces.clear();
  for (size_t i = 0; i < samples.num_vertices(); ++i) samples.confidences[i] = samples.labels[i] == 1 ? 0.0f : 0.05f;
  fs::create_directories(dir / "eval");
  ASSERT_TRUE(io::WritePly(dir / "eval" / "rec_accuracy.ply", samples).ok());
  std::string out;
  ASSERT_EQ(testing::RunCommand(Tool() + " --quiet --error_max_m 0.05 --eval " + (dir / "eval").string() + " --mesh " +
                                    mesh.string() + " --out " + (dir / "view").string(), &out), 0) << out;
  std::string log;
  const Shares s = Screenshot("file://" + fs::absolute(dir / "view" / "index.html").string() + "#mode=error&preset=top",
                              dir / "error.png", &log);
  EXPECT_EQ(log.find(":CONSOLE"), std::string::npos) << log;
  EXPECT_GT(s.red, 0.1) << log;   // the 5 cm half
  EXPECT_GT(s.blue, 0.1) << log;  // the 0 cm half
}

// Share of the 3D view's pixels (the page's left 400 x 300) that are green (an object box's edges).
double GreenShare(const fs::path& png) {
  const auto img = io::ReadColorImage(png);
  EXPECT_TRUE(img.ok());
  if (!img.ok()) return 0;
  size_t green = 0, total = 0;
  for (int y = 0; y < std::min(300, img->height()); ++y)
    for (int x = 0; x < std::min(400, img->width()); ++x, ++total) {
      const uint8_t* p = img->row(y) + 3 * x;
      if (p[1] > 150 && p[0] < 80 && p[2] < 80) ++green;
    }
  return static_cast<double>(green) / static_cast<double>(total);
}

// --objects: a chair box (the class coloured green in labels.csv) above the plane is drawn in its
// class colour and listed; a trajectory carries camera frustums; a malformed objects.json is an
// error naming it.
TEST(ViewScene, HeadlessChromiumDrawsObjectBoxesInTheirClassColour) {
  SEMSLAM_REQUIRE_BUNDLE();
  if (Chromium().empty()) GTEST_SKIP() << "chromium is not installed (Debian package chromium)";
  const fs::path dir = testing::ScratchDir();
  const fs::path mesh = WriteScene(dir);
  ASSERT_TRUE(AtomicWriteString(dir / "rec" / "labels.csv",
                                "id,name,r,g,b\n1,floor,220,0,0\n2,wall,0,0,220\n5,chair,0,230,0\n").ok());
  ASSERT_TRUE(AtomicWriteString(dir / "objects.json",
                                R"({"objects": [{"id": 3, "class": "chair", "score": 0.9, "center": [0.1, 0.1, 0.2],
                                    "size": [0.4, 0.3, 0.4], "yaw": 0.4}]})").ok());
  ASSERT_TRUE(AtomicWriteString(dir / "traj.txt", "0 0 0 1 0 0 0 1\n1 0.2 0 1 0 0 0 1\n").ok());
  std::string out;
  ASSERT_EQ(testing::RunCommand(Tool() + " --quiet --mesh " + mesh.string() + " --objects " + (dir / "objects.json").string() +
                                    " --trajectory " + (dir / "traj.txt").string() + " --out " + (dir / "view").string(),
                                &out),
            0)
      << out;
  const auto scene = ReadFileToString(dir / "view" / "scene.js");
  ASSERT_TRUE(scene.ok());
  EXPECT_NE(scene->find("\"frustums\":[[0.0,0.0,1.0,1.0,0.0,0.0,0.0]"), std::string::npos) << scene->substr(0, 300);
  EXPECT_EQ(nlohmann::json::parse(*ReadFileToString(dir / "view" / "run.json"))["results"]["shown_objects"], 1);
  std::string log;
  const std::string hash = "#mode=class&preset=top";
  Screenshot("file://" + fs::absolute(dir / "view" / "index.html").string() + hash, dir / "objects.png", &log);
  EXPECT_EQ(log.find(":CONSOLE"), std::string::npos) << log;
  // The box's 12 edges, a few hundred pixels; nothing else on the page is green (the plane's classes
  // are red and blue, the background grey).
  EXPECT_GT(GreenShare(dir / "objects.png"), 0.002);
  ASSERT_TRUE(AtomicWriteString(dir / "bad.json", R"({"objects": [{"class": "chair"}]})").ok());
  EXPECT_EQ(testing::RunCommand(Tool() + " --quiet --mesh " + mesh.string() + " --objects " + (dir / "bad.json").string() +
                                    " --out " + (dir / "bad").string(),
                                &out),
            2);
  EXPECT_NE(out.find("bad.json"), std::string::npos) << out;
}

}  // namespace
}  // namespace semslam
