#pragma once
/// \file The paper's findings, checked (`clbench findings`).
///
/// Each finding of the paper's study is a rule over the comparison tables (paper_compare.hpp)
/// that the paper's own printed cells and clbench's results can both be put through: "the
/// design with the fewest navigation failures, then the lowest mean tracking RMSE", "ORB and
/// VINS fail more often than each other design", and so on. A finding is reproduced when
/// clbench's results give what the paper's cells give; it stays open while a design the rule
/// needs has not run all of its cells. The page shows, per finding, the paper's words, the
/// rule, both sides' figures and the verdict per latency regime (clbench's measured latency,
/// and the paper's latency profile), so a reader can check each verdict by hand.
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "clbench/sweep/paper_compare.hpp"

namespace clb::sweep {

/// One design in one comparison table, from one side: the paper's printed cells, or
/// clbench's results.
struct DesignScore {
  std::string estimator;  ///< clbench's estimator id
  std::string design;     ///< the paper's name of the design, e.g. "GF"
  int cells = 0;          ///< cells with a value or a dash (clbench: cells a task ran)
  int failures = 0;       ///< of them, dashes
  double mean = 0.0;      ///< mean of the other cells; NaN: none
  /// mean over every cell, a dash counted as the dash rule's bound (closed loop: a
  /// navigation failure as the 10 m its mean tracking RMSE passed); NaN: no cells or no bound
  double penalised_mean = 0.0;
  double latency_ms = 0.0;  ///< ms: clbench, over its tasks; the paper, its latency row; NaN: none
};

/// The paper's designs of `table`, in the paper's order, scored from the paper's cells
/// (`paper_side`) or from clbench's (a design with several columns: its first); a dash
/// counts as `dash_value` in DesignScore::penalised_mean (NaN: no penalised mean).
std::vector<DesignScore> designScores(const ComparisonTable& table, bool paper_side,
                                      double dash_value = std::numeric_limits<double>::quiet_NaN());

/// `scores` ranked best first by their failures, then by their mean (the open loop, where
/// the paper ranks "if track failure is added as a penalty": a track loss has no ATE).
/// A design without cells ranks last.
std::vector<DesignScore> rankedByFailures(std::vector<DesignScore> scores);

/// `scores` ranked best first by their penalised mean (the closed loop: a failure counts as
/// the bound its tracking RMSE passed). A design without cells ranks last.
std::vector<DesignScore> rankedByPenalisedMean(std::vector<DesignScore> scores);

/// A results database as the page names it (relative to the top folder), with its rows;
/// `db` empty: not given.
struct FindingsSource {
  std::string db;
  std::vector<nlohmann::json> rows;
};

struct FindingsInputs {
  std::vector<PaperTable> paper;  ///< loadPaperTables
  FindingsSource measured;        ///< the closed-loop matrix, measured latency (paper_closed_loop)
  FindingsSource paper_latency;   ///< the same, the paper's latency profile
  FindingsSource open_loop;       ///< the open-loop table (paper_open_loop)
  FindingsSource latency_sweep;   ///< the designs at constant latencies (drift_latency_designs)
  FindingsSource surface;         ///< the synthetic drift-latency surface (drift_latency_synthetic)
  double max_rmse_m = 10.0;       ///< m, the dash rule (buildTables)
  std::string page;               ///< the page, as its command names it
};

/// The command that writes the page of `in` (`clbench findings ...`), as the page names it.
std::string findingsCommand(const FindingsInputs& in);

/// The findings page (Markdown): its generating command, the databases and their code
/// versions, then each finding with its rule, the figures and the verdicts. A function of
/// its inputs. Throws InvalidArgument when a database holds tasks of more than one code
/// version or of a build that was not committed (as formatPage), or when the closed-loop
/// and open-loop databases hold no such tasks.
std::string formatFindings(const FindingsInputs& in);

}  // namespace clb::sweep
