// The object-level co-occurrence CRF (objects/cooccurrence_crf.h): learning counts, the CSV table,
// and mean-field inference on constructed maps whose answer is known.
#include "semslam/objects/cooccurrence_crf.h"

#include <cmath>

#include <gtest/gtest.h>

#include "semslam/core/file_util.h"
#include "test_paths.h"

namespace semslam::objects {
namespace {

ClassifiedObject CrfObject(const std::string& name, double x, std::vector<double> probs = {}) {
  ClassifiedObject o;
  o.class_name = name;
  o.center = Eigen::Vector3d(x, 0.0, 0.0);
  for (double& p : probs) p = std::log(p);
  o.log_probs = probs;
  return o;
}

// 30 scenes with an A next to a B and, 5 m away, a C next to a D.
std::vector<std::vector<ClassifiedObject>> CrfScenes() {
  std::vector<std::vector<ClassifiedObject>> scenes;
  for (int s = 0; s < 30; ++s)
    scenes.push_back({CrfObject("A", 0.0), CrfObject("B", 0.8), CrfObject("C", 5.0), CrfObject("D", 5.6)});
  return scenes;
}

TEST(Cooccurrence, LearnCountsNeighbourPairsAndTheCsvRoundTrips) {
  auto scenes = CrfScenes();
  scenes[0].push_back(CrfObject("A", 0.5));  // one more A: pairs A-A, A-B in scene 0
  const CooccurrenceTable t = LearnCooccurrence(scenes, 1.5);
  ASSERT_EQ(t.classes, (std::vector<std::string>{"A", "B", "C", "D"}));
  EXPECT_EQ(t.counts(t.IndexOf("A"), t.IndexOf("B")), 31.0);
  EXPECT_EQ(t.counts(t.IndexOf("B"), t.IndexOf("A")), 31.0);
  EXPECT_EQ(t.counts(t.IndexOf("A"), t.IndexOf("A")), 1.0);
  EXPECT_EQ(t.counts(t.IndexOf("C"), t.IndexOf("D")), 30.0);
  EXPECT_EQ(t.counts(t.IndexOf("A"), t.IndexOf("C")), 0.0);  // 5 m apart
  EXPECT_EQ(t.IndexOf("E"), -1);
  const auto path = testing::ScratchDir() / "cooccurrence.csv";
  ASSERT_TRUE(WriteCooccurrenceCsv(path, t).ok());
  const auto back = ReadCooccurrenceCsv(path);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->classes, t.classes);
  EXPECT_EQ(back->counts, t.counts);
}

TEST(Cooccurrence, MalformedTablesAreErrorsNamingTheLine) {
  const auto dir = testing::ScratchDir();
  const std::pair<const char*, const char*> cases[] = {
      {"a,b,count\n", ":1"},                                  // wrong header
      {"class_a,class_b,count\nA,B\n", ":2"},                 // two fields
      {"class_a,class_b,count\nA,B,-1\n", ":2"},              // negative
      {"class_a,class_b,count\nA,B,nan\n", ":2"},             // not finite
      {"class_a,class_b,count\nA,B,1\nB,A,2\n", ":3"},        // the pair twice
      {"# only a comment\n", "header"}};
  for (const auto& [text, where] : cases) {
    const auto p = dir / "bad.csv";
    ASSERT_TRUE(AtomicWriteString(p, text).ok());
    const auto t = ReadCooccurrenceCsv(p);
    ASSERT_FALSE(t.ok()) << text;
    EXPECT_NE(t.status().message().find("bad.csv"), std::string::npos) << t.status().message();
    EXPECT_NE(t.status().message().find(where), std::string::npos) << t.status().message();
  }
}

// An object torn between B (0.45) and D (0.55) next to a confident A becomes a B; the same object
// alone (beyond the radius) stays a D; a class the table lacks keeps its unary.
TEST(CooccurrenceCrf, ANeighbourCorrectsAnAmbiguousObject) {
  const CooccurrenceTable table = LearnCooccurrence(CrfScenes(), 1.5);
  const std::vector<std::string> names = {"A", "B", "C", "D", "E"};
  std::vector<ClassifiedObject> objects = {
      CrfObject("A", 0.0, {0.9, 0.025, 0.025, 0.025, 0.025}),
      CrfObject("D", 0.7, {0.1, 0.45, 0.0, 0.45 * 55 / 45, 0.0}),
      CrfObject("D", 10.0, {0.1, 0.45, 0.0, 0.45 * 55 / 45, 0.0}),
  };
  for (auto& o : objects) {  // renormalize (zeros are -inf and stay so)
    double z = 0;
    for (double l : o.log_probs) z += std::exp(l);
    for (double& l : o.log_probs) l -= std::log(z);
  }
  const auto unchanged = objects;
  CooccurrenceCrfOptions options;
  auto summary = RefineWithCooccurrence(table, names, options, &objects);
  ASSERT_TRUE(summary.ok()) << summary.status().ToString();
  EXPECT_EQ(summary->objects, 3u);
  EXPECT_EQ(summary->edges, 1u);
  EXPECT_EQ(summary->relabelled, 1u);
  auto argmax = [](const ClassifiedObject& o) {
    return std::max_element(o.log_probs.begin(), o.log_probs.end()) - o.log_probs.begin();
  };
  EXPECT_EQ(argmax(objects[0]), 0);  // A stays A
  EXPECT_EQ(argmax(objects[1]), 1);  // D -> B beside the A
  EXPECT_EQ(argmax(objects[2]), 3);  // alone: still D
  for (size_t c = 0; c < names.size(); ++c) EXPECT_DOUBLE_EQ(objects[2].log_probs[c], unchanged[2].log_probs[c]);
  EXPECT_TRUE(std::isinf(objects[1].log_probs[2]));  // an impossible class stays impossible
  // Weight 0: every distribution as it was.
  auto again = unchanged;
  options.pairwise_weight = 0.0;
  ASSERT_TRUE(RefineWithCooccurrence(table, names, options, &again).ok());
  for (size_t i = 0; i < again.size(); ++i)
    for (size_t c = 0; c < names.size(); ++c)
      EXPECT_NEAR(std::exp(again[i].log_probs[c]), std::exp(unchanged[i].log_probs[c]), 1e-12);
  // Bad options and mismatched distributions are errors.
  options.iterations = 0;
  EXPECT_FALSE(RefineWithCooccurrence(table, names, options, &again).ok());
  options = {};
  EXPECT_FALSE(RefineWithCooccurrence(table, {"A", "B"}, options, &again).ok());
}

}  // namespace
}  // namespace semslam::objects
