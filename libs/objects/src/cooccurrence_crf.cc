// Object-level co-occurrence CRF: learning, the CSV table and mean-field inference (see the header).
#include "semslam/objects/cooccurrence_crf.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include <fmt/format.h>

#include "semslam/core/file_util.h"

namespace semslam::objects {
namespace {

// Normalizes a log distribution in place (log-sum-exp 0); all -inf stays as it is.
void CrfNormalizeLog(std::vector<double>* v) {
  const double m = *std::max_element(v->begin(), v->end());
  if (!std::isfinite(m)) return;
  double sum = 0.0;
  for (const double x : *v) sum += std::exp(x - m);
  const double log_z = m + std::log(sum);
  for (double& x : *v) x -= log_z;
}

// exp of a log distribution, element by element with std::exp (Eigen's vectorized exp clamps its
// argument, so exp(-inf) would be 5.6e-309 instead of 0).
Eigen::VectorXd CrfExp(const std::vector<double>& log_p) {
  Eigen::VectorXd q(static_cast<Eigen::Index>(log_p.size()));
  for (size_t c = 0; c < log_p.size(); ++c) q(static_cast<Eigen::Index>(c)) = std::exp(log_p[c]);
  return q;
}

int CrfArgMax(const std::vector<double>& v) {
  return static_cast<int>(std::max_element(v.begin(), v.end()) - v.begin());
}

// PMI over the caller's class ids (0 where a class is not in the table).
Eigen::MatrixXd CrfPmi(const CooccurrenceTable& table, const std::vector<std::string>& class_names, double smoothing) {
  const Eigen::Index k = static_cast<Eigen::Index>(table.classes.size());
  const Eigen::MatrixXd m = table.counts.array() + smoothing;
  const Eigen::VectorXd rows = m.rowwise().sum();
  const double total = m.sum();
  const Eigen::Index n = static_cast<Eigen::Index>(class_names.size());
  Eigen::MatrixXd pmi = Eigen::MatrixXd::Zero(n, n);
  std::vector<int> index(class_names.size());
  for (size_t c = 0; c < class_names.size(); ++c) index[c] = class_names[c].empty() ? -1 : table.IndexOf(class_names[c]);
  for (Eigen::Index a = 0; a < n; ++a)
    for (Eigen::Index b = 0; b < n; ++b) {
      const int ia = index[a], ib = index[b];
      if (ia < 0 || ib < 0 || k == 0) continue;
      pmi(a, b) = std::log(m(ia, ib)) + std::log(total) - std::log(rows(ia)) - std::log(rows(ib));
    }
  return pmi;
}

}  // namespace

int CooccurrenceTable::IndexOf(const std::string& name) const {
  const auto it = std::lower_bound(classes.begin(), classes.end(), name);
  return it != classes.end() && *it == name ? static_cast<int>(it - classes.begin()) : -1;
}

CooccurrenceTable LearnCooccurrence(const std::vector<std::vector<ClassifiedObject>>& scenes, double radius_m) {
  std::set<std::string> names;
  for (const auto& scene : scenes)
    for (const auto& o : scene) names.insert(o.class_name);
  CooccurrenceTable table;
  table.classes.assign(names.begin(), names.end());
  const Eigen::Index k = static_cast<Eigen::Index>(table.classes.size());
  table.counts = Eigen::MatrixXd::Zero(k, k);
  for (const auto& scene : scenes)
    for (size_t i = 0; i < scene.size(); ++i)
      for (size_t j = i + 1; j < scene.size(); ++j) {
        if ((scene[i].center - scene[j].center).norm() > radius_m) continue;
        const int a = table.IndexOf(scene[i].class_name), b = table.IndexOf(scene[j].class_name);
        table.counts(a, b) += 1.0;
        if (a != b) table.counts(b, a) += 1.0;
      }
  return table;
}

Status WriteCooccurrenceCsv(const std::filesystem::path& path, const CooccurrenceTable& table) {
  std::ostringstream o;
  o << "# semslam object co-occurrence counts (docs/formats.md): unordered class pairs of neighbouring objects\n";
  o << "class_a,class_b,count\n";
  for (size_t a = 0; a < table.classes.size(); ++a)
    for (size_t b = a; b < table.classes.size(); ++b)
      o << table.classes[a] << "," << table.classes[b] << ","
        << fmt::format("{}", table.counts(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b))) << "\n";
  return AtomicWriteString(path, o.str());
}

Expected<CooccurrenceTable> ReadCooccurrenceCsv(const std::filesystem::path& path) {
  SEMSLAM_ASSIGN_OR_RETURN(const std::string text, ReadFileToString(path));
  std::istringstream in(text);
  std::string line;
  std::map<std::pair<std::string, std::string>, double> pairs;
  std::set<std::string> names;
  bool header = false;
  for (size_t line_no = 1; std::getline(in, line); ++line_no) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    if (!header) {
      if (line != "class_a,class_b,count")
        return ParseError(path.string(), line_no, "expected the header 'class_a,class_b,count'");
      header = true;
      continue;
    }
    const size_t c1 = line.find(','), c2 = c1 == std::string::npos ? c1 : line.find(',', c1 + 1);
    if (c2 == std::string::npos || line.find(',', c2 + 1) != std::string::npos)
      return ParseError(path.string(), line_no, "expected 'class_a,class_b,count'");
    std::string a = line.substr(0, c1), b = line.substr(c1 + 1, c2 - c1 - 1);
    double count = 0.0;
    if (a.empty() || b.empty() || !ParseDouble(line.substr(c2 + 1), &count) || !(count >= 0.0) ||
        !std::isfinite(count))
      return ParseError(path.string(), line_no, "expected two class names and a finite count >= 0");
    if (b < a) std::swap(a, b);
    if (!pairs.emplace(std::make_pair(a, b), count).second)
      return ParseError(path.string(), line_no, fmt::format("the pair {},{} is given twice", a, b));
    names.insert(a);
    names.insert(b);
  }
  if (!header) return ParseError(path.string(), 0, "no 'class_a,class_b,count' header");
  CooccurrenceTable table;
  table.classes.assign(names.begin(), names.end());
  const Eigen::Index k = static_cast<Eigen::Index>(table.classes.size());
  table.counts = Eigen::MatrixXd::Zero(k, k);
  for (const auto& [ab, count] : pairs) {
    const int a = table.IndexOf(ab.first), b = table.IndexOf(ab.second);
    table.counts(a, b) = table.counts(b, a) = count;
  }
  return table;
}

Status CooccurrenceCrfOptions::Check() const {
  if (!(neighbour_radius_m > 0.0) || !std::isfinite(neighbour_radius_m))
    return InvalidArgument(fmt::format("crf: neighbour_radius_m must be > 0, got {}", neighbour_radius_m));
  if (!(pairwise_weight >= 0.0) || !std::isfinite(pairwise_weight))
    return InvalidArgument(fmt::format("crf: pairwise_weight must be >= 0, got {}", pairwise_weight));
  if (iterations < 1 || iterations > 1000)
    return InvalidArgument(fmt::format("crf: iterations must be in [1, 1000], got {}", iterations));
  if (!(smoothing > 0.0) || !std::isfinite(smoothing))
    return InvalidArgument(fmt::format("crf: smoothing must be > 0, got {}", smoothing));
  return Status::Ok();
}

Expected<CooccurrenceCrfSummary> RefineWithCooccurrence(const CooccurrenceTable& table,
                                                        const std::vector<std::string>& class_names,
                                                        const CooccurrenceCrfOptions& options,
                                                        std::vector<ClassifiedObject>* objects) {
  SEMSLAM_RETURN_IF_ERROR(options.Check());
  const size_t n = class_names.size();
  for (const auto& o : *objects)
    if (o.log_probs.size() != n)
      return InvalidArgument(fmt::format("crf: a distribution has {} classes, the class names {}", o.log_probs.size(), n));
  CooccurrenceCrfSummary summary;
  summary.objects = objects->size();
  std::vector<std::vector<size_t>> neighbours(objects->size());
  for (size_t i = 0; i < objects->size(); ++i)
    for (size_t j = i + 1; j < objects->size(); ++j)
      if (((*objects)[i].center - (*objects)[j].center).norm() <= options.neighbour_radius_m) {
        neighbours[i].push_back(j);
        neighbours[j].push_back(i);
        ++summary.edges;
      }
  const Eigen::MatrixXd pmi = CrfPmi(table, class_names, options.smoothing);
  // Q_i(c) ~ exp(log P_i(c) + w sum_j sum_c' Q_j(c') PMI(c, c')), all objects updated together.
  std::vector<Eigen::VectorXd> q(objects->size());
  for (size_t i = 0; i < objects->size(); ++i)
    q[i] = CrfExp((*objects)[i].log_probs);
  for (int it = 0; it < options.iterations; ++it) {
    std::vector<Eigen::VectorXd> next(objects->size());
    for (size_t i = 0; i < objects->size(); ++i) {
      Eigen::VectorXd message = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
      for (const size_t j : neighbours[i]) message += pmi * q[j];
      std::vector<double> log_q((*objects)[i].log_probs);
      for (size_t c = 0; c < n; ++c) log_q[c] += options.pairwise_weight * message(static_cast<Eigen::Index>(c));
      CrfNormalizeLog(&log_q);
      next[i] = CrfExp(log_q);
    }
    q = std::move(next);
  }
  for (size_t i = 0; i < objects->size(); ++i) {
    auto& o = (*objects)[i];
    const int before = CrfArgMax(o.log_probs);
    for (size_t c = 0; c < n; ++c)
      o.log_probs[c] = q[i](static_cast<Eigen::Index>(c)) > 0.0 ? std::log(q[i](static_cast<Eigen::Index>(c)))
                                                                : -std::numeric_limits<double>::infinity();
    summary.relabelled += CrfArgMax(o.log_probs) != before;
  }
  return summary;
}

}  // namespace semslam::objects
