#include "clbench/sweep/findings.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <utility>

#include "clbench/core/error.hpp"
#include "sweep/report_text.hpp"

namespace clb::sweep {
namespace {

using internal::fixed;
using internal::kNaN;
using internal::meanOf;

const std::vector<std::string> kImus{"adis16448", "mpu6000"};

/// A verdict of one rule in one regime.
struct Verdict {
  std::string word;  ///< "reproduced", "not reproduced", "partly reproduced" or "open"
  std::string why;   ///< what decided it
};

/// One verdict of several parts (say one per IMU): open when a part is open, else the
/// parts' word when they agree, else partly reproduced.
Verdict combined(const std::vector<Verdict>& parts) {
  Verdict out;
  for (const Verdict& v : parts) {
    if (out.word.empty() || out.word == v.word)
      out.word = v.word;
    else if (out.word == "open" || v.word == "open")
      out.word = "open";
    else
      out.word = "partly reproduced";
    out.why += (out.why.empty() ? "" : "; ") + v.why;
  }
  if (out.word.empty()) out = {"open", "no results"};
  return out;
}

std::string verdictLine(const std::string& regime, const Verdict& v) {
  return "- " + regime + ": **" + v.word + "**" + (v.why.empty() ? "" : ": " + v.why) + "\n";
}

std::string listOf(const std::vector<std::string>& items) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i)
    out += (i == 0 ? "" : i + 1 == items.size() ? " and " : ", ") + items[i];
  return out;
}

/// The comparison tables of loop mode `mode` of a source; empty without rows.
std::vector<ComparisonTable> comparisons(const FindingsSource& source, const std::string& mode,
                                         const FindingsInputs& in) {
  std::vector<ComparisonTable> out;
  if (source.rows.empty()) return out;
  for (ComparisonTable& t : compareWithPaper(buildTables(source.rows, in.max_rmse_m), in.paper)) {
    if (t.mode == mode) out.push_back(std::move(t));
  }
  return out;
}

/// The paper's tables as comparisons without clbench's cells (each IMU's closed-loop
/// table, the open-loop table once).
std::vector<ComparisonTable> paperOnly(const FindingsInputs& in) {
  std::vector<ReportTable> empty;
  for (const PaperTable& p : in.paper) {
    empty.push_back({.mode = p.mode,
                     .imu = p.imu.empty() ? "any" : p.imu,
                     .metric = p.mode == "open" ? "estimation.aligned_rmse_m" : "tracking.rmse_m"});
  }
  return compareWithPaper(empty, in.paper);
}

const ComparisonTable* tableOf(const std::vector<ComparisonTable>& tables, const std::string& mode,
                               const std::string& imu = "") {
  for (const ComparisonTable& t : tables)
    if (t.mode == mode && (imu.empty() || t.imu == imu)) return &t;
  return nullptr;
}

/// "1/18 failed, 0.153 m" of a score; "no cells" when none.
std::string scoreText(const DesignScore& s) {
  if (s.cells == 0) return "no cells";
  return std::to_string(s.failures) + "/" + std::to_string(s.cells) + " failed, " +
         (std::isfinite(s.mean) ? fixed(s.mean, "%.3f") + " m" : std::string("no value"));
}

const DesignScore* scoreOf(const std::vector<DesignScore>& scores, const std::string& design) {
  for (const DesignScore& s : scores)
    if (s.design == design) return &s;
  return nullptr;
}

/// Open, naming the designs of `ours` that have run fewer cells than `paper` prints.
std::optional<Verdict> missingCells(const std::vector<DesignScore>& ours,
                                    const std::vector<DesignScore>& paper,
                                    const std::string& where) {
  std::vector<std::string> missing;
  for (const DesignScore& p : paper) {
    const DesignScore* o = scoreOf(ours, p.design);
    if (o == nullptr || o->cells < p.cells)
      missing.push_back(p.design + " (" + std::to_string(o ? o->cells : 0) + " of " +
                        std::to_string(p.cells) + ")");
  }
  if (missing.empty()) return std::nullopt;
  return Verdict{"open", where + "cells not yet run: " + listOf(missing)};
}

/// The closed-loop regimes: clbench's measured latency and the paper's latency profile.
struct Regime {
  std::string name;
  std::vector<ComparisonTable> tables;
};

/// " TEXT |": one cell of a Markdown row (built by appending: g++ 12 warns, wrongly, on
/// `" " + std::string` here).
std::string cellOf(const std::string& text) {
  std::string c(" ");
  c += text;
  c += " |";
  return c;
}

std::string tableHead(const std::vector<std::string>& columns) {
  std::string out = "|", rule = "|";
  for (const std::string& c : columns) {
    out += " " + c + " |";
    rule += "---|";
  }
  return out + "\n" + rule + "\n";
}

std::vector<std::string> headWith(const std::vector<std::string>& first,
                                  const std::vector<Regime>& regimes) {
  std::vector<std::string> out = first;
  for (const Regime& r : regimes) out.push_back(r.name);
  return out;
}

// ---- 1. GF the best; SVO and GF the two strongest -------------------------------------

std::string findingBest(const std::vector<ComparisonTable>& paper_only,
                        const std::vector<Regime>& regimes, double max_rmse_m) {
  std::string out =
      "## 1. GF is the best closed-loop design; SVO and GF are the two strongest\n\n"
      "The paper: \"Overall, *GF* appears to be the strongst performer\"; *SVO* and *GF* "
      "\"both successfully track the camera pose for all but one sequence, each. These are "
      "the two strongest performing methods.\"\n\n"
      "Rule: per IMU, the designs ranked by their mean tracking RMSE over all cells, a "
      "navigation failure (a dash) counted as the " +
      fixed(max_rmse_m, "%.0f") +
      " m its mean passed. It holds when GF ranks first and SVO second. (Ranked by failures "
      "first, MSC, which never fails with the ADIS16448 but averages over 1 m, would lead the "
      "paper's own table.)\n\n";
  const auto holds = [](const std::vector<DesignScore>& r) {
    return r.size() >= 2 && r[0].design == "GF" && r[1].design == "SVO";
  };
  std::vector<std::vector<Verdict>> parts(regimes.size());
  for (const std::string& imu : kImus) {
    const ComparisonTable* p = tableOf(paper_only, "closed", imu);
    if (p == nullptr) continue;
    const auto paper = rankedByPenalisedMean(designScores(*p, true, max_rmse_m));
    out += "IMU " + imu +
           ", best first (the penalised mean; failed cells of the cells run, the mean of the "
           "others):\n\n" +
           tableHead(headWith({"rank", "paper"}, regimes));
    std::vector<std::vector<DesignScore>> ours(regimes.size());
    for (std::size_t k = 0; k < regimes.size(); ++k) {
      if (const ComparisonTable* t = tableOf(regimes[k].tables, "closed", imu))
        ours[k] = rankedByPenalisedMean(designScores(*t, false, max_rmse_m));
    }
    const auto entry = [](const DesignScore& d) {
      return d.design + ": " + fixed(d.penalised_mean, "%.3f") + " m (" + scoreText(d) + ")";
    };
    for (std::size_t i = 0; i < paper.size(); ++i) {
      out += "| " + std::to_string(i + 1) + " | " + entry(paper[i]) + " |";
      for (const auto& o : ours)
        out += i < o.size() && o[i].cells > 0 ? cellOf(entry(o[i])) : std::string(" |");
      out += "\n";
    }
    out += "\n";
    for (std::size_t k = 0; k < regimes.size(); ++k) {
      if (auto open = missingCells(ours[k], paper, imu + ": ")) {
        parts[k].push_back(*open);
        continue;
      }
      parts[k].push_back({holds(ours[k]) == holds(paper) ? "reproduced" : "not reproduced",
                          imu + ": clbench ranks " + ours[k][0].design + ", then " +
                              ours[k][1].design + "; the paper " + paper[0].design + ", then " +
                              paper[1].design});
    }
  }
  out += "Verdicts:\n\n";
  for (std::size_t k = 0; k < regimes.size(); ++k)
    out += verdictLine(regimes[k].name, combined(parts[k]));
  return out + "\n";
}

// ---- 2. ORB and VINS fail often ---------------------------------------------------------

/// Each design's failures and cells summed over both IMUs' tables, in the paper's order.
std::vector<DesignScore> failuresOverImus(const std::vector<ComparisonTable>& tables,
                                          bool paper_side) {
  std::vector<DesignScore> out;
  for (const std::string& imu : kImus) {
    const ComparisonTable* t = tableOf(tables, "closed", imu);
    if (t == nullptr) continue;
    for (const DesignScore& s : designScores(*t, paper_side)) {
      auto sum = std::find_if(out.begin(), out.end(),
                              [&s](const DesignScore& x) { return x.design == s.design; });
      if (sum == out.end())
        sum = out.insert(out.end(), DesignScore{.estimator = s.estimator, .design = s.design});
      sum->failures += s.failures;
      sum->cells += s.cells;
    }
  }
  return out;
}

std::string findingFailures(const std::vector<ComparisonTable>& paper_only,
                            const std::vector<Regime>& regimes) {
  std::string out =
      "## 2. ORB and VINS fail often\n\n"
      "The paper: \"both *VINS* and *ORB* fail under multiple configurations\".\n\n"
      "Rule: over both IMUs, ORB and VINS each have more navigation failures (dashes) than each "
      "of SVO, MSC and GF.\n\n" +
      tableHead(headWith({"design", "paper"}, regimes));
  const auto paper = failuresOverImus(paper_only, true);
  std::vector<std::vector<DesignScore>> ours;
  for (const Regime& r : regimes) ours.push_back(failuresOverImus(r.tables, false));
  const auto text = [](const DesignScore* f) {
    return f == nullptr || f->cells == 0
               ? std::string("no cells")
               : std::to_string(f->failures) + " of " + std::to_string(f->cells);
  };
  for (const DesignScore& p : paper) {
    out += "| " + p.design + " | " + text(&p) + " |";
    for (const auto& o : ours) out += cellOf(text(scoreOf(o, p.design)));
    out += "\n";
  }
  const auto holds = [](const std::vector<DesignScore>& f) {
    const auto failures = [&f](const char* d) {
      const DesignScore* s = scoreOf(f, d);
      return s == nullptr ? 0 : s->failures;
    };
    const int often = std::min(failures("ORB"), failures("VINS"));
    return often > std::max({failures("SVO"), failures("MSC"), failures("GF")});
  };
  out += "\nVerdicts:\n\n";
  for (std::size_t k = 0; k < regimes.size(); ++k) {
    const auto open = missingCells(ours[k], paper, "");
    const Verdict v =
        open ? *open
             : Verdict{holds(ours[k]) == holds(paper) ? "reproduced" : "not reproduced",
                       std::string("the rule ") + (holds(ours[k]) ? "holds" : "does not hold") +
                           " for clbench and " + (holds(paper) ? "holds" : "does not hold") +
                           " for the paper"};
    out += verdictLine(regimes[k].name, v);
  }
  return out + "\n";
}

// ---- 3. The low-end IMU is worse --------------------------------------------------------

/// A design's penalised means with the two IMUs; NaN where it lacks the table.
struct ImuPair {
  DesignScore high, low;  ///< with the ADIS16448, with the MPU6000
  bool complete(const ImuPair& paper) const {
    return high.cells >= paper.high.cells && low.cells >= paper.low.cells && high.cells > 0 &&
           low.cells > 0;
  }
  bool worse_low() const { return low.penalised_mean > high.penalised_mean; }
};

std::map<std::string, ImuPair> imuPairs(const std::vector<ComparisonTable>& tables, bool paper_side,
                                        double max_rmse_m) {
  std::map<std::string, ImuPair> out;
  if (const ComparisonTable* t = tableOf(tables, "closed", "adis16448"))
    for (const DesignScore& s : designScores(*t, paper_side, max_rmse_m)) out[s.design].high = s;
  if (const ComparisonTable* t = tableOf(tables, "closed", "mpu6000"))
    for (const DesignScore& s : designScores(*t, paper_side, max_rmse_m)) out[s.design].low = s;
  return out;
}

std::string findingImu(const std::vector<ComparisonTable>& paper_only,
                       const std::vector<Regime>& regimes, double max_rmse_m) {
  std::string out =
      "## 3. The low-end IMU is worse\n\n"
      "The paper: \"high-end IMUs provide the best error scaling to ground speed\"; *MSC* \"is "
      "significantly affected by the IMU data quality, as it fails to navigate for multiple "
      "low-end IMU cases\".\n\n"
      "Rule: per design, worse with the MPU6000 than with the ADIS16448 means a higher mean "
      "tracking RMSE over all cells, a navigation failure counted as " +
      fixed(max_rmse_m, "%.0f") +
      " m (finding 1's penalised mean). It is reproduced for a design when clbench's direction "
      "is the paper's. Each entry: the penalised mean with the ADIS16448 / the MPU6000 "
      "(failed cells in brackets) and the direction.\n\n" +
      tableHead(headWith({"design", "paper"}, regimes));
  const auto paper = imuPairs(paper_only, true, max_rmse_m);
  std::vector<std::map<std::string, ImuPair>> ours;
  for (const Regime& r : regimes) ours.push_back(imuPairs(r.tables, false, max_rmse_m));
  const auto text = [](const ImuPair& p) {
    if (p.high.cells == 0 || p.low.cells == 0) return std::string("-");
    return fixed(p.high.penalised_mean, "%.3f") + " (" + std::to_string(p.high.failures) + ") / " +
           fixed(p.low.penalised_mean, "%.3f") + " (" + std::to_string(p.low.failures) +
           ") m: " + (p.worse_low() ? "worse" : "not worse");
  };
  std::vector<std::string> designs;
  if (const ComparisonTable* t = tableOf(paper_only, "closed"))
    for (const DesignScore& s : designScores(*t, true)) designs.push_back(s.design);
  for (const std::string& d : designs) {
    out += "| " + d + " | " + text(paper.count(d) ? paper.at(d) : ImuPair{}) + " |";
    for (const auto& o : ours) out += cellOf(text(o.count(d) ? o.at(d) : ImuPair{}));
    out += "\n";
  }
  out += "\nVerdicts:\n\n";
  for (std::size_t k = 0; k < regimes.size(); ++k) {
    std::vector<Verdict> parts;
    for (const std::string& d : designs) {
      const ImuPair p = paper.count(d) ? paper.at(d) : ImuPair{};
      const ImuPair o = ours[k].count(d) ? ours[k].at(d) : ImuPair{};
      if (!o.complete(p)) {
        parts.push_back({"open", d + " has not run all cells with both IMUs"});
        continue;
      }
      parts.push_back({p.worse_low() == o.worse_low() ? "reproduced" : "not reproduced",
                       d + (o.worse_low() ? " worse" : " not worse") +
                           " with the MPU6000 (the "
                           "paper: " +
                           (p.worse_low() ? "worse" : "not worse") + ")"});
    }
    out += verdictLine(regimes[k].name, combined(parts));
  }
  return out + "\n";
}

// ---- 4. Latency hurts ------------------------------------------------------------------

/// "latency.constant_ms=50" of a column label: 50; NaN without it.
double constantLatencyOf(const std::string& label) {
  const std::string key = " latency.constant_ms=";
  const auto at = label.find(key);
  if (at == std::string::npos) return kNaN;
  try {
    return std::stod(label.substr(at + key.size()));
  } catch (const std::exception&) {
    return kNaN;
  }
}

/// One design's cells that two comparison tables (two latency regimes) both ran.
struct PairedCells {
  std::string design;
  int cells = 0;                       ///< run in both
  std::array<int, 2> failures{};       ///< of them, dashes in the first, the second
  std::array<double, 2> latency_ms{};  ///< ms, mean cell latency over `cells`; NaN: none
  int both_ok = 0;                     ///< of `cells`, a dash in neither
  std::array<double, 2> mean{};        ///< m, mean cell value over `both_ok`; NaN: none
  int higher = 0;                      ///< of `both_ok`, a higher value in the second
};

/// The paper's designs of `a` (in its order) paired with the same estimator's column of
/// `b`, cell for cell by (trajectory, speed).
std::vector<PairedCells> pairedCells(const ComparisonTable& a, const ComparisonTable& b) {
  std::vector<PairedCells> out;
  std::set<std::string> seen;
  for (std::size_t ca = 0; ca < a.columns.size(); ++ca) {
    const ComparisonColumn& column = a.columns[ca];
    if (column.paper_design.empty() || !seen.insert(column.estimator).second) continue;
    const auto cb = std::find_if(b.columns.begin(), b.columns.end(),
                                 [&](const auto& c) { return c.estimator == column.estimator; });
    if (cb == b.columns.end()) continue;
    PairedCells p{.design = column.paper_design};
    std::array<std::vector<double>, 2> latencies, values;
    for (std::size_t ra = 0; ra < a.rows.size(); ++ra) {
      const auto rb = std::find(b.rows.begin(), b.rows.end(), a.rows[ra]);
      if (rb == b.rows.end()) continue;
      const std::array<const ReportCell*, 2> cell{
          &a.cells[ra][ca].ours, &b.cells[static_cast<std::size_t>(rb - b.rows.begin())]
                                         [static_cast<std::size_t>(cb - b.columns.begin())]
                                             .ours};
      if (cell[0]->repeats == 0 || cell[1]->repeats == 0) continue;
      ++p.cells;
      for (std::size_t k = 0; k < 2; ++k) {
        p.failures[k] += cell[k]->dash;
        if (cell[k]->latencies > 0) latencies[k].push_back(cell[k]->latency_ms);
      }
      if (cell[0]->dash || cell[1]->dash) continue;
      ++p.both_ok;
      for (std::size_t k = 0; k < 2; ++k) values[k].push_back(cell[k]->mean);
      p.higher += cell[1]->mean > cell[0]->mean;
    }
    for (std::size_t k = 0; k < 2; ++k) {
      p.latency_ms[k] = meanOf(latencies[k]);
      p.mean[k] = meanOf(values[k]);
    }
    out.push_back(p);
  }
  return out;
}

std::string findingLatency(const FindingsInputs& in, const std::vector<Regime>& regimes) {
  std::string out =
      "## 4. Latency hurts closed-loop tracking\n\n"
      "The paper: \"The reduction of visual estimation latency contributes to the "
      "improvement [of GF over ORB], since the open-loop outcomes of *ORB* and *GF* are "
      "similar in terms of drift, but are quite different in terms of latency\"; \"meeting "
      "standard frame-rate latency levels (~30ms) is best, and quite possibly essential\". The "
      "paper ran no latency sweep: it read the effect from its designs' differences.\n\n"
      "Rule: each design at constant modelled latencies (`" +
      (in.latency_sweep.db.empty() ? std::string("drift_latency_designs") : in.latency_sweep.db) +
      "`): the mean tracking RMSE over the trajectories it ran without a dash, per latency. "
      "Latency hurts a design when it has more failures at its largest latency than at its "
      "smallest, or as many and a higher mean. Reproduced when it hurts every design with both "
      "IMUs, partly when it hurts some.\n\n";
  std::vector<Verdict> parts;
  if (in.latency_sweep.rows.empty()) {
    out += "No results of the latency sweep.\n\n";
    parts.push_back({"open", "the latency sweep has not run"});
  }
  for (const ReportTable& t : in.latency_sweep.rows.empty()
                                  ? std::vector<ReportTable>{}
                                  : buildTables(in.latency_sweep.rows, in.max_rmse_m)) {
    if (t.mode != "closed") continue;
    // per design: latency -> (failures, values)
    std::map<std::string, std::map<double, std::pair<int, std::vector<double>>>> by_design;
    std::map<std::string, std::map<double, double>> delivered;
    std::vector<std::string> order;
    std::set<double> latencies;
    for (std::size_t e = 0; e < t.estimators.size(); ++e) {
      const double latency = constantLatencyOf(t.estimators[e]);
      if (!std::isfinite(latency)) continue;
      const std::string id = estimatorOfColumn(t.estimators[e]);
      if (std::find(order.begin(), order.end(), id) == order.end()) order.push_back(id);
      latencies.insert(latency);
      auto& [failures, values] = by_design[id][latency];
      for (const auto& line : t.cells) {
        const ReportCell& c = line[e];
        if (c.repeats == 0) continue;
        if (c.dash)
          ++failures;
        else
          values.push_back(c.mean);
      }
      delivered[id][latency] = t.latency_ms[e];
    }
    out += "IMU " + t.imu +
           ": mean tracking RMSE (m; failed cells in brackets) at each "
           "constant latency (ms; the mean capture-to-delivery latency below it)\n\n";
    std::vector<std::string> head{"design"};
    for (double l : latencies) head.push_back(fixed(l, "%g") + " ms");
    head.push_back("hurts");
    out += tableHead(head);
    for (const std::string& id : order) {
      out += "| " + id + " |";
      const auto& series = by_design[id];
      for (double l : latencies) {
        const auto it = series.find(l);
        if (it == series.end()) {
          out += " |";
          continue;
        }
        out += cellOf(fixed(meanOf(it->second.second), "%.3f") +
                      (it->second.first > 0 ? " (" + std::to_string(it->second.first) + ")" : "") +
                      "<br>" + fixed(delivered[id][l], "%.1f"));
      }
      std::string hurts = "-";
      if (series.size() >= 2) {
        const auto& lo = series.begin()->second;
        const auto& hi = series.rbegin()->second;
        const bool worse =
            hi.first != lo.first ? hi.first > lo.first : meanOf(hi.second) > meanOf(lo.second);
        hurts = worse ? "yes" : "no";
        parts.push_back({worse ? "reproduced" : "not reproduced",
                         id + " with the " + t.imu + (worse ? ": hurts" : ": does not hurt")});
      }
      out += cellOf(hurts) + "\n";
    }
    out += "\n";
  }
  // the two regimes side by side, cell for cell: the paper's latencies against this machine's
  if (regimes.size() == 2 && !regimes[0].tables.empty() && !regimes[1].tables.empty()) {
    out +=
        "The two regimes side by side, per design and IMU, on the cells both have run: their "
        "navigation failures and mean latency under measured latency / under the paper's "
        "latency profile, and over the cells neither failed, the mean tracking RMSE and in how "
        "many of them the paper's latency gave the higher value.\n\n" +
        tableHead({"design", "IMU", "cells", "failures", "latency (ms)", "tracking RMSE (m)",
                   "higher with the paper's latency"});
    for (const std::string& imu : kImus) {
      const ComparisonTable* a = tableOf(regimes[0].tables, "closed", imu);
      const ComparisonTable* b = tableOf(regimes[1].tables, "closed", imu);
      if (a == nullptr || b == nullptr) continue;
      for (const PairedCells& p : pairedCells(*a, *b)) {
        if (p.cells == 0) continue;
        out += "| " + p.design + " | " + imu + " | " + std::to_string(p.cells) + " | " +
               std::to_string(p.failures[0]) + " / " + std::to_string(p.failures[1]) + " | " +
               fixed(p.latency_ms[0], "%.1f") + " / " + fixed(p.latency_ms[1], "%.1f") + " | " +
               fixed(p.mean[0], "%.3f") + " / " + fixed(p.mean[1], "%.3f") + " | " +
               std::to_string(p.higher) + " of " + std::to_string(p.both_ok) + " |\n";
      }
    }
    out += "\n";
  }
  // the synthetic surface: how much latency costs at each drift
  if (!in.surface.rows.empty()) {
    const auto maps = buildDriftLatencyMaps(in.surface.rows, in.max_rmse_m);
    std::vector<double> drifts;
    for (const DriftLatencyMap& m : maps)
      for (double d : m.drift_percent)
        if (std::find(drifts.begin(), drifts.end(), d) == drifts.end()) drifts.push_back(d);
    std::sort(drifts.begin(), drifts.end());
    std::vector<std::string> head{"map"};
    for (double d : drifts) head.push_back(fixed(d, "%g") + " %");
    out += "The drift-latency surface (`" + in.surface.db +
           "`, the synthetic estimator: the true pose with a set drift, through the latency "
           "model and the fusion filter): per drift, the tracking RMSE at the largest latency "
           "over that at the smallest (1.00: latency costs nothing).\n\n" +
           tableHead(head);
    for (const DriftLatencyMap& m : maps) {
      out += "| " + m.stem() + " |";
      for (double d : drifts) {
        const auto at = std::find(m.drift_percent.begin(), m.drift_percent.end(), d);
        if (at == m.drift_percent.end()) {
          out += " |";
          continue;
        }
        const auto& cells = m.cells[static_cast<std::size_t>(at - m.drift_percent.begin())];
        const ReportCell& lo = cells.front();
        const ReportCell& hi = cells.back();
        out += cellOf(lo.dash || hi.dash || lo.repeats == 0 || hi.repeats == 0
                          ? std::string("-")
                          : fixed(hi.mean / lo.mean, "%.2f"));
      }
      out += "\n";
    }
    out += "\n";
  }
  out += "Verdict (the latency sweep, one regime: modelled latencies):\n\n" +
         verdictLine("clbench", combined(parts));
  return out + "\n";
}

// ---- 5. The open-loop ranking ----------------------------------------------------------

std::string findingOpenLoop(const FindingsInputs& in,
                            const std::vector<ComparisonTable>& paper_only) {
  std::string out =
      "## 5. The open-loop ranking: GF the lowest ATE, VINS the highest; SVO the lowest "
      "latency, VINS the highest\n\n"
      "The paper (open-loop simulation, 1.0 m/s): \"If track failure is added as a penalty to "
      "the simulation performance outcomes ... *GF* typically has the lowest ATE, while *VINS* "
      "has the highest ATE. Furthermore, the relative orders of latencies for different VI-SLAM "
      "agree: *SVO* is lowest, and *VINS* is highest.\"\n\n"
      "Rule: the designs ranked by their track failures (dashes), then by their mean ATE "
      "(`estimation.aligned_rmse_m`) over their other trajectories; and by their mean latency. "
      "Reproduced when the first and the last of each order are the paper's.\n\n";
  const ComparisonTable* p = tableOf(paper_only, "open");
  const std::vector<ComparisonTable> ours_tables = comparisons(in.open_loop, "open", in);
  if (p == nullptr) return out + "The paper's open-loop table is missing.\n\n";
  const auto paper = rankedByFailures(designScores(*p, true));
  std::vector<DesignScore> ours;
  std::string imu;
  if (!ours_tables.empty()) {
    ours = rankedByFailures(designScores(ours_tables.front(), false));
    imu = ours_tables.front().imu;
  }
  const auto byLatency = [](std::vector<DesignScore> s) {
    std::stable_sort(s.begin(), s.end(), [](const DesignScore& a, const DesignScore& b) {
      const bool av = std::isfinite(a.latency_ms), bv = std::isfinite(b.latency_ms);
      if (av != bv) return av;
      return av && a.latency_ms < b.latency_ms;
    });
    return s;
  };
  const auto paper_latency = byLatency(paper);
  const auto ours_latency = byLatency(ours);
  out +=
      tableHead({"rank", "paper, ATE", "clbench, ATE" + (imu.empty() ? "" : " (IMU " + imu + ")"),
                 "paper, latency", "clbench, latency"});
  for (std::size_t i = 0; i < paper.size(); ++i) {
    const auto at = [i](const std::vector<DesignScore>& s, bool latency) {
      if (i >= s.size() || s[i].cells == 0) return std::string();
      return s[i].design + ": " +
             (latency ? fixed(s[i].latency_ms, "%.1f") + " ms" : scoreText(s[i]));
    };
    out += "| " + std::to_string(i + 1) + " | " + at(paper, false) + " | " + at(ours, false) +
           " | " + at(paper_latency, true) + " | " + at(ours_latency, true) + " |\n";
  }
  out += "\nVerdict:\n\n";
  Verdict v;
  if (auto open = missingCells(ours, paper, "")) {
    v = *open;
  } else {
    const auto ends = [](const std::vector<DesignScore>& a, const std::vector<DesignScore>& b) {
      return a.front().design == b.front().design && a.back().design == b.back().design;
    };
    const auto order = [](const std::vector<DesignScore>& s) {
      std::string o;
      for (const DesignScore& x : s) o += (o.empty() ? "" : " < ") + x.design;
      return o;
    };
    v = combined(
        {{ends(ours, paper) ? "reproduced" : "not reproduced",
          "ATE " + order(ours) + " (the paper: " + order(paper) + ")"},
         {ends(ours_latency, paper_latency) ? "reproduced" : "not reproduced",
          "latency " + order(ours_latency) + " (the paper: " + order(paper_latency) + ")"}});
  }
  return out + verdictLine("clbench, measured latency", v) + "\n";
}

}  // namespace

std::vector<DesignScore> designScores(const ComparisonTable& table, bool paper_side,
                                      double dash_value) {
  std::vector<DesignScore> out;
  std::set<std::string> seen;
  for (std::size_t c = 0; c < table.columns.size(); ++c) {
    const ComparisonColumn& column = table.columns[c];
    if (column.paper_design.empty() || !seen.insert(column.estimator).second) continue;
    DesignScore s{.estimator = column.estimator, .design = column.paper_design};
    std::vector<double> values;
    double latency_sum = 0.0;
    int latency_n = 0;
    for (const auto& line : table.cells) {
      const ComparisonCell& cell = line[c];
      if (paper_side ? !cell.paper.present() : cell.ours.repeats == 0) continue;
      ++s.cells;
      const bool dash = paper_side ? cell.paper.dash() : cell.ours.dash;
      if (dash)
        ++s.failures;
      else
        values.push_back(paper_side ? cell.paper.value : cell.ours.mean);
      if (!paper_side && cell.ours.latencies > 0) {
        latency_sum += cell.ours.latency_ms * cell.ours.latencies;
        latency_n += cell.ours.latencies;
      }
    }
    if (paper_side) {
      std::vector<double> latencies;
      for (const auto& groups : table.groups) {
        const PaperValue& l = groups[c].paper_latency_ms;
        if (l.present() && !l.dash()) latencies.push_back(l.value);
      }
      s.latency_ms = meanOf(latencies);
    } else {
      s.latency_ms = latency_n > 0 ? latency_sum / latency_n : kNaN;
    }
    s.mean = meanOf(values);
    double sum = dash_value * s.failures;
    for (double v : values) sum += v;
    s.penalised_mean = s.cells > 0 && std::isfinite(dash_value) ? sum / s.cells : kNaN;
    out.push_back(s);
  }
  return out;
}

std::vector<DesignScore> rankedByFailures(std::vector<DesignScore> scores) {
  std::stable_sort(scores.begin(), scores.end(), [](const DesignScore& a, const DesignScore& b) {
    if ((a.cells == 0) != (b.cells == 0)) return b.cells == 0;  // a design that ran nothing last
    if (a.failures != b.failures) return a.failures < b.failures;
    const bool av = std::isfinite(a.mean), bv = std::isfinite(b.mean);
    if (av != bv) return av;
    return av && a.mean < b.mean;
  });
  return scores;
}

std::vector<DesignScore> rankedByPenalisedMean(std::vector<DesignScore> scores) {
  std::stable_sort(scores.begin(), scores.end(), [](const DesignScore& a, const DesignScore& b) {
    const bool av = std::isfinite(a.penalised_mean), bv = std::isfinite(b.penalised_mean);
    if (av != bv) return av;
    return av && a.penalised_mean < b.penalised_mean;
  });
  return scores;
}

std::string findingsCommand(const FindingsInputs& in) {
  std::string out = "clbench findings";
  const auto add = [&out](const char* flag, const FindingsSource& s) {
    if (!s.db.empty()) out += std::string(" ") + flag + " " + s.db;
  };
  add("--measured", in.measured);
  add("--paper-latency", in.paper_latency);
  add("--open-loop", in.open_loop);
  add("--latency-sweep", in.latency_sweep);
  add("--surface", in.surface);
  return out + " --out " + in.page;
}

std::string formatFindings(const FindingsInputs& in) {
  if (in.measured.rows.empty() && in.paper_latency.rows.empty() && in.open_loop.rows.empty())
    throw InvalidArgument(
        "findings: no closed-loop or open-loop results (--measured, --paper-latency, "
        "--open-loop)");
  const std::vector<ComparisonTable> paper_only = paperOnly(in);
  const std::vector<Regime> regimes{
      {"clbench, measured latency", comparisons(in.measured, "closed", in)},
      {"clbench, the paper's latency", comparisons(in.paper_latency, "closed", in)}};
  const std::string command = findingsCommand(in);
  std::string out = "# The paper's findings, checked\n\n";
  out += "<!-- Generated by `" + command +
         "`; do not edit. A test (Docs.GeneratedPagesMatchTheirCommands) fails when this page "
         "differs from what its databases give. -->\n\n";
  out +=
      "Each finding of the paper is a rule that the paper's printed cells and clbench's "
      "results are both put through; a finding is **reproduced** when clbench's results give "
      "what the paper's cells give, **not reproduced** when they do not, **partly reproduced** "
      "when some parts do (per IMU, per design), and **open** while a design the rule needs has "
      "not run all of its cells. clbench's designs are this project's own implementations of "
      "the paper's (docs/estimators.md); a cell is the mean over the repeats run so far, and "
      "a dash is a navigation failure closed loop (mean tracking RMSE over " +
      fixed(in.max_rmse_m, "%.0f") +
      " m, or a repeat stopped before its path's end: diverged, left the world, dead-reckoned "
      "past its bound), a track loss open loop. Why each verdict comes out as it does is "
      "[docs/findings.md](../findings.md)'s to say.\n\n";
  out += tableHead({"results", "database", "finished tasks", "code version"});
  std::set<std::string> versions;
  for (const auto& [what, src] : std::vector<std::pair<std::string, const FindingsSource*>>{
           {"closed loop, measured latency", &in.measured},
           {"closed loop, the paper's latency", &in.paper_latency},
           {"open loop, measured latency", &in.open_loop},
           {"designs at constant latencies", &in.latency_sweep},
           {"the synthetic drift-latency surface", &in.surface}}) {
    if (src->db.empty()) {
      out += "| " + what + " | not given | | |\n";
      continue;
    }
    const auto finished = std::count_if(src->rows.begin(), src->rows.end(), internal::isFinished);
    std::string version = "-";
    if (finished > 0) versions.insert(version = codeVersionOf(src->rows, src->db));
    out += "| " + what + " | `" + src->db + "` | " + std::to_string(finished) + " | `" + version +
           "` |\n";
  }
  out += versions.size() <= 1
             ? "\nEvery result on this page is of one code version.\n\n"
             : "\nThe results are of " + std::to_string(versions.size()) +
                   " code versions: a finding that reads two databases compares two builds.\n\n";
  out += findingBest(paper_only, regimes, in.max_rmse_m);
  out += findingFailures(paper_only, regimes);
  out += findingImu(paper_only, regimes, in.max_rmse_m);
  out += findingLatency(in, regimes);
  out += findingOpenLoop(in, paper_only);
  return out;
}

}  // namespace clb::sweep
