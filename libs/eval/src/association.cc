#include "semslam/eval/association.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>

#include "number_text.h"

namespace semslam::eval {
namespace {

int64_t RoundNs(double seconds) { return static_cast<int64_t>(std::llround(seconds * 1e9)); }

// Heap-driven greedy association over the merged sequence of both stamp lists.
//   Key: the stamp as compared (double seconds or int64 ns), est keys already shifted by offset.
//   Tie order of associate.py: (diff, a, b) with a the GT stamp and b the *unshifted* estimate stamp.
template <typename Key>
std::vector<StampPair> GreedyAssociate(const std::vector<Key>& gk, const std::vector<Key>& ek_shifted,
                                       const std::vector<Key>& ek_orig, Key max_diff) {
  const size_t ng = gk.size(), ne = ek_shifted.size();
  const size_t n = ng + ne;
  std::vector<StampPair> out;
  if (ng == 0 || ne == 0) return out;
  // Merged order: by key, GT first on equal keys, then by index (both lists are sorted).
  struct Node {
    Key key;
    bool is_gt;
    size_t index;
  };
  std::vector<Node> nodes;
  nodes.reserve(n);
  size_t i = 0, j = 0;
  while (i < ng || j < ne) {
    if (j >= ne || (i < ng && !(ek_shifted[j] < gk[i]))) {
      nodes.push_back({gk[i], true, i});
      ++i;
    } else {
      nodes.push_back({ek_shifted[j], false, j});
      ++j;
    }
  }
  std::vector<int64_t> prev(n), next(n);
  for (size_t k = 0; k < n; ++k) {
    prev[k] = static_cast<int64_t>(k) - 1;
    next[k] = k + 1 < n ? static_cast<int64_t>(k + 1) : -1;
  }
  std::vector<char> alive(n, 1);

  struct Candidate {
    Key diff;
    Key a;  // GT stamp
    Key b;  // unshifted estimate stamp
    size_t g, e;
    int64_t left, right;
  };
  auto greater = [](const Candidate& x, const Candidate& y) {
    if (x.diff != y.diff) return y.diff < x.diff;
    if (x.a != y.a) return y.a < x.a;
    if (x.b != y.b) return y.b < x.b;
    if (x.g != y.g) return x.g > y.g;
    return x.e > y.e;
  };
  // Candidates between initial neighbours are sorted once; the few that appear later (the outer
  // neighbours of a taken pair becoming adjacent) go to a small heap. The next greedy pick is the
  // smaller of the two fronts.
  std::vector<Candidate> initial;
  initial.reserve(n / 2 + 1);
  std::vector<Candidate> heap;  // min-heap through `greater`
  bool into_heap = false;
  auto consider = [&](int64_t l, int64_t r) {
    if (l < 0 || r < 0) return;
    const Node& x = nodes[static_cast<size_t>(l)];
    const Node& y = nodes[static_cast<size_t>(r)];
    if (x.is_gt == y.is_gt) return;
    const Node& g = x.is_gt ? x : y;
    const Node& e = x.is_gt ? y : x;
    // associate.py: abs(a - (b + offset)) < max_difference
    const Key d = g.key >= e.key ? g.key - e.key : e.key - g.key;
    if (!(d < max_diff)) return;
    const Candidate c{d, g.key, ek_orig[e.index], g.index, e.index, l, r};
    if (into_heap) {
      heap.push_back(c);
      std::push_heap(heap.begin(), heap.end(), greater);
    } else {
      initial.push_back(c);
    }
  };
  for (size_t k = 0; k + 1 < n; ++k) consider(static_cast<int64_t>(k), static_cast<int64_t>(k + 1));
  std::sort(initial.begin(), initial.end(), [&](const Candidate& x, const Candidate& y) { return greater(y, x); });
  into_heap = true;

  size_t next_initial = 0;
  while (next_initial < initial.size() || !heap.empty()) {
    Candidate c;
    if (heap.empty() || (next_initial < initial.size() && !greater(initial[next_initial], heap.front()))) {
      c = initial[next_initial++];
    } else {
      std::pop_heap(heap.begin(), heap.end(), greater);
      c = heap.back();
      heap.pop_back();
    }
    if (!alive[static_cast<size_t>(c.left)] || !alive[static_cast<size_t>(c.right)]) continue;
    alive[static_cast<size_t>(c.left)] = 0;
    alive[static_cast<size_t>(c.right)] = 0;
    out.push_back({c.g, c.e});
    const int64_t p = prev[static_cast<size_t>(c.left)];
    const int64_t q = next[static_cast<size_t>(c.right)];
    if (p >= 0) next[static_cast<size_t>(p)] = q;
    if (q >= 0) prev[static_cast<size_t>(q)] = p;
    consider(p, q);
  }
  std::sort(out.begin(), out.end(),
            [](const StampPair& x, const StampPair& y) { return x.gt != y.gt ? x.gt < y.gt : x.est < y.est; });
  return out;
}

}  // namespace

const char* StampArithmeticName(StampArithmetic a) { return a == StampArithmetic::kTumDouble ? "tum" : "exact"; }

Expected<StampArithmetic> ParseStampArithmetic(const std::string& name) {
  if (name == "tum") return StampArithmetic::kTumDouble;
  if (name == "exact") return StampArithmetic::kExactNs;
  return InvalidArgument("unknown stamp arithmetic '" + name + "' (expected tum or exact)");
}

Status AssociationOptions::Check() const {
  if (!std::isfinite(max_diff_s) || max_diff_s <= 0)
    return InvalidArgument("max_diff must be a positive number of seconds, got " + internal::FixedText(max_diff_s));
  if (!std::isfinite(offset_s)) return InvalidArgument("offset must be finite");
  if (!std::isfinite(max_interpolation_gap_s) || max_interpolation_gap_s < 0)
    return InvalidArgument("max_interpolation_gap must be >= 0 seconds (0 = no limit)");
  if (t_start_s && !std::isfinite(*t_start_s)) return InvalidArgument("t_start must be finite");
  if (t_end_s && !std::isfinite(*t_end_s)) return InvalidArgument("t_end must be finite");
  if (t_start_s && t_end_s && *t_end_s <= *t_start_s)
    return InvalidArgument("t_end (" + internal::FixedText(*t_end_s, 3) + " s) must be after t_start (" + internal::FixedText(*t_start_s, 3) + " s)");
  return Status::Ok();
}

double TumSeconds(int64_t t_ns) {
  if constexpr (std::numeric_limits<long double>::digits >= 64) {
    // Fast path: ns and 1e9 are exact in x87 extended precision and the division is correctly
    // rounded to 64 bits, so the result is within 2^-11 double-ulp of the true value. Rounding it
    // to double is then correct unless it lies that close to a midpoint between two doubles.
    const long double ld = static_cast<long double>(t_ns) / 1e9L;
    const double d = static_cast<double>(ld);
    const long double below = std::nextafter(d, -std::numeric_limits<double>::infinity());
    const long double above = std::nextafter(d, std::numeric_limits<double>::infinity());
    const long double r = ld - static_cast<long double>(d);
    const long double half = 0.5L * (r >= 0 ? above - d : d - below);
    if (std::abs(std::abs(r) - half) > half * (1.0L / 256)) return d;
  }
  const std::string text = FormatNsAsSeconds(t_ns, 9);
  return std::strtod(text.c_str(), nullptr);
}

std::vector<StampPair> AssociateStamps(const std::vector<int64_t>& gt_ns, const std::vector<int64_t>& est_ns,
                                       double max_diff_s, double offset_s, StampArithmetic arithmetic) {
  if (arithmetic == StampArithmetic::kExactNs) {
    const int64_t off = RoundNs(offset_s);
    std::vector<int64_t> shifted(est_ns.size());
    for (size_t j = 0; j < est_ns.size(); ++j) shifted[j] = est_ns[j] + off;
    return GreedyAssociate<int64_t>(gt_ns, shifted, est_ns, RoundNs(max_diff_s));
  }
  std::vector<double> g(gt_ns.size()), e(est_ns.size()), es(est_ns.size());
  for (size_t i = 0; i < gt_ns.size(); ++i) g[i] = TumSeconds(gt_ns[i]);
  for (size_t j = 0; j < est_ns.size(); ++j) {
    e[j] = TumSeconds(est_ns[j]);
    es[j] = e[j] + offset_s;  // associate.py: b + offset
  }
  return GreedyAssociate<double>(g, es, e, max_diff_s);
}

std::string ExplainNoMatches(const Trajectory& gt, const Trajectory& est, const AssociationOptions& options,
                             const std::string& gt_name, const std::string& est_name) {
  std::ostringstream m;
  if (gt.empty() || est.empty()) {
    m << "no matching stamps: " << (gt.empty() ? gt_name : est_name) << " has no poses";
    return m.str();
  }
  const double gs = NsToSeconds(gt.start_ns()), ge = NsToSeconds(gt.end_ns());
  const double es = NsToSeconds(est.start_ns()) + options.offset_s, ee = NsToSeconds(est.end_ns()) + options.offset_s;
  m << "no matching stamps between " << gt_name << " (" << gt.size() << " poses, t in [" << internal::FixedText(gs) << ", " << internal::FixedText(ge)
    << "] s) and " << est_name << " (" << est.size() << " poses, t";
  if (options.offset_s != 0) m << " + offset " << internal::FixedText(options.offset_s);
  m << " in [" << internal::FixedText(es) << ", " << internal::FixedText(ee) << "] s) with max_diff " << internal::FixedText(options.max_diff_s) << " s: ";
  const double ag = std::max(std::abs(gs), std::abs(ge)), ae = std::max(std::abs(es), std::abs(ee));
  if (ag > 0 && ae > 0 && std::max(ae / ag, ag / ae) > 1e8 && std::max(ae / ag, ag / ae) < 1e10) {
    const bool est_big = ae > ag;
    m << "the " << (est_big ? est_name : gt_name) << "'s stamps are about 1e"
      << static_cast<int>(std::lround(std::log10(est_big ? ae / ag : ag / ae))) << " times larger than the "
      << (est_big ? gt_name : est_name)
      << "'s: stamps in nanoseconds read as seconds? (EuRoC CSV stamps are ns: use --gt_format/--est_format "
         "euroc, or write TUM files in seconds)";
    return m.str();
  }
  const double window_start = gs + options.t_start_s.value_or(-std::numeric_limits<double>::infinity());
  const double window_end = gs + options.t_end_s.value_or(std::numeric_limits<double>::infinity());
  if ((options.t_start_s || options.t_end_s) && (ee < window_start || es > window_end)) {
    m << "no estimate stamp lies in the --t_start_s/--t_end_s window [" << internal::FixedText(window_start) << ", " << internal::FixedText(window_end)
      << "] s";
    return m.str();
  }
  if (ee < gs || es > ge) {
    m << "the time ranges are disjoint; an offset of " << internal::FixedText(gs - (es - options.offset_s))
      << " s would align their starts (--time_offset_s " << internal::FixedText(gs - (es - options.offset_s))
      << ", formerly --offset " << internal::FixedText(gs - (es - options.offset_s)) << ")";
    return m.str();
  }
  if (options.interpolate_gt) {
    m << "no estimate stamp lies inside the GT range with bracketing GT poses at most "
      << internal::FixedText(options.max_interpolation_gap_s) << " s apart (--max_interpolation_gap_s)";
    return m.str();
  }
  // Overlapping ranges: report the closest pair of stamps.
  double best = std::numeric_limits<double>::infinity();
  const int64_t off = RoundNs(options.offset_s);
  size_t i = 0;
  for (size_t j = 0; j < est.size(); ++j) {
    const int64_t t = est.stamp(j) + off;
    while (i + 1 < gt.size() && gt.stamp(i + 1) <= t) ++i;
    best = std::min(best, std::abs(NsToSeconds(gt.stamp(i) - t)));
    if (i + 1 < gt.size()) best = std::min(best, std::abs(NsToSeconds(gt.stamp(i + 1) - t)));
  }
  m << "the ranges overlap but the closest stamps are " << internal::FixedText(best) << " s apart (not < max_diff); "
    << "increase --max_time_diff_s (formerly --max_diff), check --time_offset_s (formerly --offset), or use "
       "--interpolate_gt";
  return m.str();
}

Expected<PoseMatches> MatchTrajectories(const Trajectory& gt, const Trajectory& est, const AssociationOptions& options,
                                        const std::string& gt_name, const std::string& est_name) {
  SEMSLAM_RETURN_IF_ERROR(options.Check());
  PoseMatches out;
  if (!gt.empty() && !est.empty()) {
    const int64_t off = RoundNs(options.offset_s);
    const int64_t lo =
        options.t_start_s ? gt.start_ns() + RoundNs(*options.t_start_s) : std::numeric_limits<int64_t>::min();
    const int64_t hi =
        options.t_end_s ? gt.start_ns() + RoundNs(*options.t_end_s) : std::numeric_limits<int64_t>::max();
    std::vector<size_t> kept;
    std::vector<int64_t> kept_ns;
    kept.reserve(est.size());
    kept_ns.reserve(est.size());
    for (size_t j = 0; j < est.size(); ++j) {
      const int64_t t = est.stamp(j) + off;
      if (t < lo || t > hi) continue;
      kept.push_back(j);
      kept_ns.push_back(est.stamp(j));
    }
    auto add = [&](int64_t gt_t, const Rigid3d& gt_pose, size_t gi, size_t ej) {
      out.gt_t_ns.push_back(gt_t);
      out.est_t_ns.push_back(est.stamp(ej));
      out.gt.push_back(gt_pose);
      out.est.push_back(est.pose(ej));
      out.gt_index.push_back(gi);
      out.est_index.push_back(ej);
    };
    if (options.interpolate_gt) {
      const int64_t gap = RoundNs(options.max_interpolation_gap_s);
      for (size_t j : kept) {
        const int64_t t = est.stamp(j) + off;
        const auto pose = gt.Interpolate(t, gap);
        if (!pose) continue;
        auto it = std::upper_bound(gt.stamps().begin(), gt.stamps().end(), t);
        const size_t gi = static_cast<size_t>(it - gt.stamps().begin()) - 1;
        add(t, *pose, gi, j);
      }
    } else {
      const auto pairs =
          AssociateStamps(gt.stamps(), kept_ns, options.max_diff_s, options.offset_s, options.arithmetic);
      for (const auto& p : pairs) add(gt.stamp(p.gt), gt.pose(p.gt), p.gt, kept[p.est]);
    }
  }
  if (out.empty()) return FailedPrecondition(ExplainNoMatches(gt, est, options, gt_name, est_name));
  return out;
}

}  // namespace semslam::eval
