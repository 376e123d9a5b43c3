// vio_loop_query_benchmark [DATASET] [KEYFRAMES] [VOCABULARY]
// Loop-closure speed: vocabulary load time; per-keyframe query time (BoW transform + inverted-index
// query) with KEYFRAMES (1000) entries in the database, against the naive peer in the same run (the
// same L1 score against every stored vector, no inverted index). The database holds the ORB
// features of the dataset's frames (cycled when it has fewer frames than KEYFRAMES). Wall and CPU ms.
#include <algorithm>
#include <cstdio>
#include <ctime>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "semslam/core/timer.h"
#include "semslam/datasets/frame_source.h"
#include "semslam/vio/loop_closure.h"
#include "semslam/vio/vio_run.h"

using namespace semslam;

static double LoopBenchCpuMs() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

static double LoopBenchMedian(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

int main(int argc, char** argv) {
  cv::setNumThreads(1);
  const std::string dataset = argc > 1 ? argv[1] : SEMSLAM_BENCH_DEFAULT_DATA;
  const size_t keyframes = argc > 2 ? std::stoul(argv[2]) : 1000;
  const std::string vocabulary_file = argc > 3 ? argv[3] : vio::DefaultVocabularyPath().string();
  std::vector<double> load_wall, load_cpu;
  vio::Vocabulary voc;
  for (int pass = 0; pass < 10; ++pass) {
    Stopwatch w;
    const double c0 = LoopBenchCpuMs();
    auto v = vio::Vocabulary::Load(vocabulary_file);
    load_cpu.push_back(LoopBenchCpuMs() - c0);
    load_wall.push_back(w.ElapsedSeconds() * 1e3);
    if (!v.ok()) {
      std::fprintf(stderr, "%s\n", v.status().ToString().c_str());
      return 2;
    }
    voc = std::move(*v);
  }
  std::printf("vocabulary %s: %zu words, %zu nodes; load median %.2f ms wall, %.2f ms CPU (10 loads)\n",
              vocabulary_file.c_str(), voc.num_words(), voc.num_nodes(), LoopBenchMedian(load_wall),
              LoopBenchMedian(load_cpu));
  auto source = datasets::OpenDataset(dataset);
  if (!source.ok()) {
    std::fprintf(stderr, "%s\n", source.status().ToString().c_str());
    return 2;
  }
  datasets::ReadOptions read;
  read.gray = true;
  read.depth = false;
  read.imu = false;
  std::vector<std::vector<vio::OrbDescriptor>> descriptors;
  const size_t distinct = std::min(keyframes, (*source)->size());
  for (size_t i = 0; i < distinct; ++i) {
    auto f = (*source)->Read(i, read);
    if (!f.ok()) return 2;
    const GrayImage gray = !f->gray.empty() ? f->gray : ToGray(f->color);
    descriptors.push_back(vio::ExtractLoopFeatures(gray, DepthImage(), (*source)->camera(), {}).descriptors);
  }
  vio::KeyframeDatabase db(voc.num_words());
  std::vector<vio::BowVector> stored;
  for (size_t k = 0; k < keyframes; ++k) {
    stored.push_back(voc.Transform(descriptors[k % distinct]));
    db.Add(stored.back());
  }
  std::vector<double> tr_wall, tr_cpu, q_wall, q_cpu, peer_wall, peer_cpu;
  size_t agree = 0;
  for (size_t i = 0; i < distinct; i += std::max<size_t>(1, distinct / 100)) {
    double c0 = LoopBenchCpuMs();
    Stopwatch w;
    const vio::BowVector bow = voc.Transform(descriptors[i]);
    tr_wall.push_back(w.ElapsedSeconds() * 1e3);
    tr_cpu.push_back(LoopBenchCpuMs() - c0);
    c0 = LoopBenchCpuMs();
    Stopwatch wq;
    const auto results = db.Query(bow, db.size(), 5);
    q_wall.push_back(wq.ElapsedSeconds() * 1e3);
    q_cpu.push_back(LoopBenchCpuMs() - c0);
    c0 = LoopBenchCpuMs();
    Stopwatch wp;
    size_t best = 0;
    double best_score = -1;
    for (size_t k = 0; k < stored.size(); ++k) {
      const double s = vio::BowScore(bow, stored[k]);
      if (s > best_score) best_score = s, best = k;
    }
    peer_wall.push_back(wp.ElapsedSeconds() * 1e3);
    peer_cpu.push_back(LoopBenchCpuMs() - c0);
    if (!results.empty() && results[0].id % distinct == best % distinct) ++agree;
  }
  std::printf("database %zu keyframes (%zu distinct frames of %s), %zu queries\n", keyframes, distinct,
              dataset.c_str(), q_wall.size());
  std::printf("  BoW transform (500 ORB)    median %.3f ms wall, %.3f ms CPU\n", LoopBenchMedian(tr_wall),
              LoopBenchMedian(tr_cpu));
  std::printf("  inverted-index query       median %.3f ms wall, %.3f ms CPU\n", LoopBenchMedian(q_wall),
              LoopBenchMedian(q_cpu));
  std::printf("  peer: linear L1 scan       median %.3f ms wall, %.3f ms CPU (ratio %.1fx CPU)\n",
              LoopBenchMedian(peer_wall), LoopBenchMedian(peer_cpu),
              LoopBenchMedian(peer_cpu) / std::max(1e-9, LoopBenchMedian(q_cpu)));
  std::printf("  same best keyframe as the peer: %zu / %zu\n", agree, q_wall.size());
  return 0;
}
