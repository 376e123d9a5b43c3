// Object-level CRF over label co-occurrence (002 Sec. 3.3, issue 19 item 3): the class
// distributions of nearby map objects correct each other through how often their classes appear
// together. Nodes are map objects, edges join objects whose box centres lie within
// neighbour_radius_m; the unary term is each object's recursive-Bayes distribution, the pairwise
// term rewards class pairs by their pointwise mutual information in a co-occurrence table,
//   E(c) = -sum_i log P_i(c_i) - w * sum_(i,j) PMI(c_i, c_j),  PMI(a, b) = log P(a, b) / (P(a) P(b)),
// and mean-field inference (parallel updates, `iterations` rounds) gives each object's marginal.
// PMI rather than log P(a, b) so that frequent classes gain nothing for being frequent.
//
// The table: counts of class pairs seen as neighbours in ground-truth object maps
// (LearnCooccurrence over the generator's gt_objects.json, `dataset cooccurrence`), stored as CSV
// "class_a,class_b,count" (symmetric: one row per unordered pair; a class with itself is a pair
// of two objects of that class), with add-`smoothing` counts over every pair of the table's classes.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "semslam/core/status.h"

namespace semslam::objects {

struct CooccurrenceTable {
  std::vector<std::string> classes;  // sorted, unique
  Eigen::MatrixXd counts;            // symmetric, classes x classes

  // -1 when absent.
  int IndexOf(const std::string& name) const;
};

struct ClassifiedObject {  // what the CRF needs of a map object
  std::string class_name;  // unused by inference (kept for the caller's reports)
  Eigen::Vector3d center;
  std::vector<double> log_probs;  // over the caller's class ids, normalized
};

// Counts unordered pairs of objects whose centres are within radius_m, in each scene separately.
CooccurrenceTable LearnCooccurrence(const std::vector<std::vector<ClassifiedObject>>& scenes, double radius_m);

Status WriteCooccurrenceCsv(const std::filesystem::path& path, const CooccurrenceTable& table);
// Errors name the file and line: a malformed row, a negative or non-finite count, a repeated pair.
Expected<CooccurrenceTable> ReadCooccurrenceCsv(const std::filesystem::path& path);

struct CooccurrenceCrfOptions {
  double neighbour_radius_m = 1.5;  // edges: box centres at most this far apart (as learned)
  double pairwise_weight = 0.5;     // w; 0 leaves the distributions as they are
  int iterations = 10;
  double smoothing = 1.0;           // add-k counts of every pair of the table's classes
  Status Check() const;
};

struct CooccurrenceCrfSummary {
  size_t objects = 0, edges = 0;
  size_t relabelled = 0;  // objects whose most probable class changed
};

// Replaces each object's log_probs by its CRF marginal. `class_names[c]` names class id c of the
// distributions (an empty name, or one not in the table, keeps its unary only: PMI 0 for it).
Expected<CooccurrenceCrfSummary> RefineWithCooccurrence(const CooccurrenceTable& table,
                                                        const std::vector<std::string>& class_names,
                                                        const CooccurrenceCrfOptions& options,
                                                        std::vector<ClassifiedObject>* objects);

}  // namespace semslam::objects
