#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "semslam/core/file_util.h"
#include "semslam/core/image.h"
#include "semslam/core/label_set.h"
#include "semslam/core/mesh.h"
#include "test_paths.h"

namespace semslam {
namespace {
namespace fs = std::filesystem;

TEST(DepthImage, RawConversionBothWays) {
  RawDepthImage raw(5, 1);
  raw.at(0, 0) = 0;
  raw.at(1, 0) = 5000;
  raw.at(2, 0) = 1;
  raw.at(3, 0) = 65535;
  raw.at(4, 0) = 12345;
  const DepthImage d = DepthFromRaw(raw, 5000.0);
  EXPECT_EQ(d.at(0, 0), 0.0f);
  EXPECT_EQ(d.at(1, 0), 1.0f);
  EXPECT_FLOAT_EQ(d.at(2, 0), 0.0002f);
  EXPECT_EQ(d.at(3, 0), 0.0f);  // 65535 invalid by default
  EXPECT_FLOAT_EQ(d.at(4, 0), 2.469f);
  EXPECT_TRUE(DepthToRaw(d, 5000.0) == [&] {
    RawDepthImage r = raw;
    r.at(3, 0) = 0;
    return r;
  }());
  // mm scale, custom invalid list, out-of-range and non-finite depths.
  EXPECT_EQ(DepthFromRaw(raw, 1000.0, {12345}).at(4, 0), 0.0f);
  EXPECT_EQ(DepthFromRaw(raw, 1000.0, {12345}).at(3, 0), 65.535f);
  DepthImage big(3, 1);
  big.at(0, 0) = 100.0f;  // 500000 units does not fit
  big.at(1, 0) = std::nanf("");
  big.at(2, 0) = -1.0f;
  const RawDepthImage rb = DepthToRaw(big, 5000.0);
  EXPECT_EQ(rb.at(0, 0), 0);
  EXPECT_EQ(rb.at(1, 0), 0);
  EXPECT_EQ(rb.at(2, 0), 0);
}

TEST(DepthImage, StatsAndGray) {
  DepthImage d(4, 1);
  d.at(0, 0) = 1.0f;
  d.at(1, 0) = 3.0f;
  d.at(2, 0) = 2.0f;
  const DepthStats s = ComputeDepthStats(d);
  EXPECT_EQ(s.valid, 3u);
  EXPECT_EQ(s.total, 4u);
  EXPECT_EQ(s.min_m, 1.0);
  EXPECT_EQ(s.max_m, 3.0);
  EXPECT_EQ(s.median_m, 2.0);
  ColorImage rgb(1, 1, 3);
  rgb.at(0, 0, 0) = 255;
  const GrayImage g = ToGray(rgb);
  EXPECT_NEAR(g.at(0, 0), 0.299 * 255, 1.0);
}

TEST(LabelSet, CsvRoundTripAndErrors) {
  const LabelSet indoor = IndoorLabelSet();
  EXPECT_EQ(indoor.size(), indoor::kNumClasses);
  EXPECT_EQ(indoor.FindById(indoor::kWall)->name, "wall");
  EXPECT_EQ(indoor.FindByName("floor")->id, indoor::kFloor);
  auto back = LabelSet::ParseCsv(indoor.ToCsv(), "mem.csv");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ASSERT_EQ(back->size(), indoor.size());
  for (size_t i = 0; i < indoor.size(); ++i) {
    EXPECT_EQ(back->labels()[i].id, indoor.labels()[i].id);
    EXPECT_EQ(back->labels()[i].name, indoor.labels()[i].name);
    EXPECT_EQ(back->labels()[i].rgb, indoor.labels()[i].rgb);
  }
  const fs::path dir = testing::ScratchDir();
  ASSERT_TRUE(indoor.WriteCsv(dir / "labels.csv").ok());
  EXPECT_EQ(LabelSet::ReadCsv(dir / "labels.csv")->size(), indoor.size());
  auto bad = LabelSet::ParseCsv("id,name,r,g,b\n1,a,0,0,0\n# x\n2,b,0,0\n", "l.csv");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("l.csv:4:"), std::string::npos) << bad.status().message();
  EXPECT_FALSE(LabelSet::ParseCsv("1,a,0,0,0\n1,b,0,0,0\n", "d.csv").ok());  // duplicated id
  EXPECT_FALSE(LabelSet::ParseCsv("1,a,0,0,300\n", "c.csv").ok());
  // Unknown ids still get a deterministic colour.
  EXPECT_EQ(indoor.Color(900), indoor.Color(900));
}

TEST(FileUtil, AtomicWriteCommitsOnlyComplete) {
  const fs::path dir = testing::ScratchDir();
  ASSERT_TRUE(AtomicWriteString(dir / "sub" / "a.txt", "hello").ok());
  EXPECT_EQ(*ReadFileToString(dir / "sub" / "a.txt"), "hello");
  const Status failed = AtomicWrite(dir / "sub" / "a.txt", [](std::ostream& o) {
    o << "half";
    return IoError("disk on fire");
  });
  EXPECT_FALSE(failed.ok());
  EXPECT_EQ(*ReadFileToString(dir / "sub" / "a.txt"), "hello");
  size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir / "sub")) files += e.is_regular_file();
  EXPECT_EQ(files, 1u);  // no temporary left behind
  const fs::path tmp = TemporaryPathFor(dir / "img.png");
  EXPECT_EQ(tmp.extension(), ".png");
  EXPECT_EQ(tmp.parent_path(), dir);
  EXPECT_NE(TemporaryPathFor(dir / "img.png"), tmp);
  // Writing where a folder is expected fails cleanly.
  ASSERT_TRUE(AtomicWriteString(dir / "file", "x").ok());
  EXPECT_FALSE(AtomicWriteString(dir / "file" / "inner.txt", "y").ok());
  EXPECT_EQ(ReadFileToString(dir / "missing").status().code(), StatusCode::kNotFound);
  EXPECT_FALSE(ReadFileToString(dir).ok());
}

TEST(FileUtil, StrictParsingAndSplitting) {
  double v;
  int64_t i;
  EXPECT_TRUE(ParseDouble("1.5e-3", &v));
  EXPECT_EQ(v, 1.5e-3);
  EXPECT_FALSE(ParseDouble("1.5x", &v));
  EXPECT_FALSE(ParseDouble("", &v));
  EXPECT_FALSE(ParseDouble("nan", &v));
  EXPECT_FALSE(ParseDouble("inf", &v));
  EXPECT_TRUE(ParseDouble("nan", &v, true));
  EXPECT_FALSE(ParseDouble("1e999", &v));
  EXPECT_TRUE(ParseInt64("-1403715273262142976", &i));
  EXPECT_EQ(i, -1403715273262142976LL);
  EXPECT_FALSE(ParseInt64("12.0", &i));
  EXPECT_FALSE(ParseInt64("99999999999999999999", &i));
  EXPECT_EQ(SplitWhitespace(" a\tb  c \r"), (std::vector<std::string>{"a", "b", "c"}));
  EXPECT_EQ(SplitString("a,,b", ','), (std::vector<std::string>{"a", "", "b"}));
  EXPECT_EQ(Trim(" \t x y \r\n"), "x y");
}

// ParseDouble's from_chars fast path must give strtod's value (bit for bit) and strtod's verdict,
// where ERANGE counts as a failure only on overflow (+-HUGE_VAL): an underflowing value such as the
// subnormal 1e-310 is valid input (issue 14).
// Natural order: digit runs as numbers (stamp names of a 20 s sequence, frame numbers without
// padding), the rest byte by byte, fewer leading zeros first; a strict weak order (sorting a
// shuffled list gives one result).
TEST(FileUtil, NaturalLessComparesDigitRunsAsNumbers) {
  EXPECT_TRUE(NaturalLess("3.000000", "11.000000"));
  EXPECT_FALSE(NaturalLess("11.000000", "3.000000"));
  EXPECT_TRUE(NaturalLess("img9.png", "img10.png"));
  EXPECT_TRUE(NaturalLess("a", "a1"));
  EXPECT_TRUE(NaturalLess("1", "01"));
  EXPECT_FALSE(NaturalLess("01", "1"));
  EXPECT_TRUE(NaturalLess("a2b", "a10"));
  EXPECT_TRUE(NaturalLess("A", "a"));
  EXPECT_FALSE(NaturalLess("x7", "x7"));
  EXPECT_TRUE(NaturalLess("99999999999999999999998", "99999999999999999999999"));  // beyond int64
  const std::vector<std::string> want = {"0.5", "1.000000", "2", "02", "2.5", "3.000000", "10", "11.000000",
                                         "f1", "f2", "f10", "f10a"};
  std::vector<std::string> v = want;
  std::mt19937 rng(3);
  for (int k = 0; k < 20; ++k) {
    std::shuffle(v.begin(), v.end(), rng);
    std::sort(v.begin(), v.end(), NaturalLess);
    EXPECT_EQ(v, want);
  }
}

TEST(FileUtil, ParseDoubleMatchesStrtod) {
  std::vector<std::string> tokens = {"0",     "-0",      "0.000000", "+1.5",   " 1",     "1 ",      "0x1p3",  ".5",
                                     "5.",    "-.5e-3",  "1e-310",   "-1e-320", "1e-400", "1e308",   "1.8e308", "INF",
                                     "-nan",  "1e",      "1e+",      "--1",    "1.2.3",  "4.9e-324", "2.2250738585072014e-308"};
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> mantissa(-10.0, 10.0);
  std::uniform_int_distribution<int> exponent(-300, 300);
  char buf[64];
  for (int k = 0; k < 3000; ++k) {
    const double x = mantissa(rng) * std::pow(10.0, exponent(rng) / (k % 3 == 0 ? 1 : 30));
    const char* formats[] = {"%.17g", "%.6f", "%g", "%.9e", "%.15g"};
    std::snprintf(buf, sizeof(buf), formats[k % 5], x);
    tokens.push_back(buf);
  }
  for (const std::string& t : tokens) {
    for (bool allow_non_finite : {false, true}) {
      errno = 0;
      char* end = nullptr;
      const double ref = std::strtod(t.c_str(), &end);
      const bool overflow = errno == ERANGE && std::fabs(ref) == HUGE_VAL;
      const bool ref_ok = end == t.c_str() + t.size() && !overflow && (allow_non_finite || std::isfinite(ref));
      double v = 12345.0;
      ASSERT_EQ(ParseDouble(t, &v, allow_non_finite), ref_ok) << "'" << t << "'";
      if (ref_ok && !std::isnan(ref)) {
        EXPECT_EQ(std::memcmp(&v, &ref, sizeof v), 0) << "'" << t << "'";
      }
      if (!ref_ok) {
        EXPECT_EQ(v, 12345.0) << "'" << t << "' changed the output on failure";
      }
    }
  }
}

// SplitWhitespace splits like `istream >> std::string` in the C locale.
TEST(FileUtil, SplitWhitespaceMatchesStreamExtraction) {
  std::mt19937 rng(3);
  const std::string alphabet = "ab1.-, \t\n\v\f\r#";
  for (int k = 0; k < 2000; ++k) {
    std::string line;
    for (int n = static_cast<int>(rng() % 24); n > 0; --n) line += alphabet[rng() % alphabet.size()];
    std::vector<std::string> ref;
    std::istringstream in(line);
    for (std::string tok; in >> tok;) ref.push_back(tok);
    EXPECT_EQ(SplitWhitespace(line), ref) << "'" << line << "'";
  }
}

TEST(Mesh, ValidateBoundsArea) {
  Mesh m;
  m.vertices = {{0, 0, 0}, {2, 0, 0}, {0, 3, 0}};
  m.faces = {{0, 1, 2}};
  EXPECT_TRUE(m.Validate().ok());
  EXPECT_DOUBLE_EQ(m.SurfaceArea(), 3.0);
  Eigen::Vector3f lo, hi;
  ASSERT_TRUE(m.Bounds(&lo, &hi));
  EXPECT_EQ(hi, Eigen::Vector3f(2, 3, 0));
  m.labels = {1, 2};
  EXPECT_FALSE(m.Validate().ok());
  m.labels.clear();
  m.faces.push_back({0, 1, 3});
  EXPECT_FALSE(m.Validate().ok());
  EXPECT_FALSE(Mesh().Bounds(&lo, &hi));
}

}  // namespace
}  // namespace semslam
