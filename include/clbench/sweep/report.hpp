#pragma once
/// \file The paper's tables from a sweep's results database.
///
/// One table per (loop mode, IMU): rows trajectory x speed, columns estimator (in the
/// order tasks first use them; a sweep's other axes, say `estimator.tracking_prior` or
/// `latency.cpu_scale`, make one column per value, labelled "orb
/// estimator.tracking_prior=imu", so no cell mixes settings), cells the mean over repeats of the
/// headline metric, then an average row (mean of the column's non-dash cells) and a latency row
/// (mean of `latency_ms.mean` over the column's completed tasks, in ms). Closed loop: tracking RMSE
/// (`tracking.rmse_m`); a cell is a dash when a repeat has no tracking RMSE (crashed, timed out) or
/// the mean exceeds `max_rmse_m` (the paper's navigation failure rule, 10 m). Open loop: estimation
/// error after alignment (`estimation.aligned_rmse_m`); a cell is a dash when a repeat did not end
/// "ok" (the paper omits track loss).
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "clbench/sim/summary.hpp"
#include "clbench/sweep/paper_tables.hpp"

namespace clb::sweep {

/// One cell: the repeats of one (trajectory, speed, estimator). A cell no task ran keeps
/// the defaults; in a cell that ran, a statistic without values is NaN.
struct ReportCell {
  int repeats = 0;          ///< finished tasks of the cell (ok, failed or error)
  int values = 0;           ///< of them, with a finite metric
  double mean = 0.0;        ///< mean metric over `values`
  double min = 0.0;         ///< smallest metric of `values`
  double max = 0.0;         ///< largest metric of `values`
  int latencies = 0;        ///< repeats with a finite `latency_ms.mean`
  double latency_ms = 0.0;  ///< ms, mean `latency_ms.mean` over `latencies`
  int computes = 0;         ///< repeats with a finite `compute_ms.mean`
  double compute_ms = 0.0;  ///< ms, mean `compute_ms.mean` (the processing span) over `computes`
  int goal_missed = 0;      ///< repeats whose robot ended outside failure.goal_radius_m
  bool dash = true;         ///< omitted under the rule above
};

/// The mark of a cell with a run that did not arrive (ReportCell::goal_missed): "*" after a
/// value that is not a dash, else empty; kGoalNote explains it under a table.
std::string goalMark(const ReportCell& c);
extern const char* const kGoalNote;

struct ReportTable {
  std::string mode;  ///< "closed" or "open"
  std::string imu;
  std::string metric;  ///< the column of the results database
  std::string title;
  std::vector<std::pair<std::string, double>> rows;  ///< (trajectory, speed m/s)
  /// the columns: an estimator id, then " key=value" for each other axis of the sweep
  /// (e.g. "orb estimator.tracking_prior=imu")
  std::vector<std::string> estimators;
  std::vector<std::vector<ReportCell>> cells;  ///< [row][estimator]
  std::vector<double> latency_ms;              ///< per estimator; NaN when none
  std::vector<double> average;                 ///< per estimator; NaN when every cell is a dash
};

/// The estimator id of a column of ReportTable::estimators (the label up to its first space).
std::string estimatorOfColumn(const std::string& label);

/// Builds the tables from database rows (see results_db.hpp); rows still running are ignored.
std::vector<ReportTable> buildTables(const std::vector<nlohmann::json>& rows,
                                     double max_rmse_m = 10.0);

/// The tables as "md", "latex" or "csv" (long form: one line per cell). Throws InvalidArgument.
std::string formatTables(const std::vector<ReportTable>& tables, const std::string& format);

/// Colour (RGB) of the i-th estimator of a table in the plots.
std::array<std::uint8_t, 3> estimatorColor(std::size_t i);

/// A box plot (PNG bytes, 900 x 500 px) of `table`'s metric: one box per estimator in
/// each speed group, over every trajectory and repeat that has a value (quartiles,
/// median, whiskers at min and max). Throws InvalidArgument when there is no value.
std::vector<unsigned char> renderBoxPlotPng(const std::vector<nlohmann::json>& rows,
                                            const ReportTable& table);

/// `table`'s metric against the mean capture-to-delivery latency (PNG bytes): per
/// column without its latency axes (`latency`, `latency.*`) a line through the mean
/// metric at each value of those axes, placed at the mean latency of its tasks (without a
/// latency axis: at each latency rounded to 0.1 ms), over every trajectory, speed and
/// repeat with both values. Empty when the table has fewer than two such latencies
/// (nothing to plot against).
std::vector<unsigned char> renderLatencyPlotPng(const std::vector<nlohmann::json>& rows,
                                                const ReportTable& table);

/// The drift-latency surface of the paper's Fig. 1, measured: for rows whose sweep varies
/// the synthetic estimator's drift (axis `estimator.drift_percent`) and the modelled latency
/// (axis `latency.constant_ms`), the headline metric of each (drift, latency) over the
/// repeats. One map per (loop mode, IMU, trajectory, speed, other axes: say
/// `estimator.yaw_drift_deg_per_m`); a cell follows the tables' rules (ReportCell: mean over
/// repeats, a dash for a repeat without a value or a mean above `max_rmse_m` closed loop, a
/// repeat that did not end ok open loop).
struct DriftLatencyMap {
  std::string mode;  ///< "closed" or "open"
  std::string imu;
  std::string trajectory;
  double speed_mps = 0.0;
  std::string series;                          ///< the column without the two axes, e.g. "synthetic
                                               ///< estimator.yaw_drift_deg_per_m=0.1"
  std::string metric;                          ///< the column of the results database
  std::vector<double> drift_percent;           ///< %, the map's rows, ascending
  std::vector<double> latency_ms;              ///< ms, its columns, ascending
  std::vector<std::vector<ReportCell>> cells;  ///< [drift][latency]; repeats 0 where no task ran
  /// A design placed on the map (markDesigns): where it sits, and what it scored there.
  struct Mark {
    std::string label;           ///< its column (ReportTable::estimators), e.g. "gf"
    double drift_percent = 0.0;  ///< %, its mean drift (relative translation error)
    double segment_m = 0.0;      ///< m, the segment length the drift is measured over
    double latency_ms = 0.0;     ///< ms, its mean capture-to-delivery latency
    double metric = 0.0;         ///< its mean metric (the map's column); NaN: none
    int tasks = 0;               ///< tasks averaged
  };
  std::vector<Mark> marks;
  /// A file name stem: "closed_adis16448_s1_1.0" and "_KEY-VALUE" per other axis (the
  /// key's last part).
  std::string stem() const;
};

/// The maps of `rows` (database rows; rows still running are ignored); empty when no row
/// has both axes. Throws InvalidArgument when an axis value is not a number (naming the
/// task and the column).
std::vector<DriftLatencyMap> buildDriftLatencyMaps(const std::vector<nlohmann::json>& rows,
                                                   double max_rmse_m = 10.0);

/// Marks on each map the designs of `rows` (another study's database rows, say the paper
/// study's closed-loop matrix): per column (ReportTable::estimators) of the finished tasks of
/// the map's loop mode, IMU, trajectory and speed, one mark at its mean drift and its mean
/// latency (`latency_ms.mean`), labelled with its mean metric (the map's). A task's drift
/// is its relative translation error over its longest evaluated segment
/// (`estimation.relative.N.trans_mean_percent` with the largest `segment_m`), which for the
/// synthetic estimator without heading drift reads its drift_percent. Rows of the synthetic
/// estimator, and tasks without a drift or a latency, mark nothing.
void markDesigns(std::vector<DriftLatencyMap>& maps, const std::vector<nlohmann::json>& rows);

/// A heat map (PNG bytes) of `map`: latency across, drift up, each cell coloured by its
/// mean metric on a logarithmic scale (the legend bar beside it) and labelled with it; a
/// dash cell grey and crossed, labelled with its repeats that have a value; each mark a
/// ringed dot where its drift and latency fall between the map's rows (their drift_percent,
/// in log) and columns (their cells' mean capture-to-delivery latency, linear), clamped to
/// the map's edges and then labelled "beyond the map", labelled with its column and metric.
/// Throws InvalidArgument when no cell has a value.
std::vector<unsigned char> renderDriftLatencyMapPng(const DriftLatencyMap& map);

/// A top view (PNG bytes) of one row of `table` (trajectory, speed): the actual paths of
/// every finished repeat, coloured by estimator as in the box plot, over the desired path
/// and the world's walls (the paper's Figs. 6-7). Reads `actual.tum` and `desired.tum` of
/// each task's run directory under `sweep_dir`. Throws InvalidArgument when no task of
/// the row has a run directory, FileError / ConfigError for unreadable ones.
std::string renderPathOverlayPng(const std::vector<nlohmann::json>& rows, const ReportTable& table,
                                 std::size_t row, const std::filesystem::path& sweep_dir);

/// A figure of a report: its file name in the plots folder, a caption, its PNG bytes.
struct ReportFigure {
  std::string file;     ///< e.g. "compare_closed_adis16448.png"
  std::string caption;  ///< what it shows, one line
  std::vector<unsigned char> png;
};

/// The figures of the tables of `rows` (`report --plots`, and a page's figures): with
/// `paper` (loadPaperTables), per comparison with the paper a scatter of clbench against the
/// paper (compare_MODE_IMU.png, renderComparisonPng), else per table a box plot
/// (boxplot_MODE_IMU.png); when the rows have a latency axis (`latency`, `latency.*`), per
/// table whose latencies vary its RMSE-latency plot (latency_MODE_IMU.png); per drift-latency map
/// its heat map (heatmap_STEM.png), with the designs of `mark_rows` marked (markDesigns). Rows
/// that form drift-latency maps get only their maps (and comparisons): a box or a line per
/// drift and latency setting would crowd the tables' figures. The path overlays, which need
/// the run directories, are not among them. Throws as the renderers and compareWithPaper do.
std::vector<ReportFigure> reportFigures(const std::vector<nlohmann::json>& rows,
                                        const std::vector<PaperTable>& paper = {},
                                        double max_rmse_m = 10.0,
                                        const std::vector<nlohmann::json>& mark_rows = {});

/// What a results page names besides its database's contents.
struct PageOptions {
  std::string db = "docs/results/status.db";  ///< the database, as the page's commands name it
  std::string page = "docs/results.md";       ///< the page, as the page's commands name it
  double max_rmse_m = 10.0;                   ///< m, the navigation failure rule of the tables
  /// sweeps (names in the config root's sweeps/) whose cost on the database's machine the
  /// page estimates from its wall times (estimate.hpp), on that machine's cores at once
  std::vector<std::string> cost_sweeps = {"paper_closed_loop", "paper_open_loop"};
  std::string title = "Results";  ///< the page's heading
  /// the test that checks the page against its database, as the page's comment names it
  std::string test = "Docs.ResultsPageMatchesItsDatabase";
  /// the paper's tables (loadPaperTables): when given, the tables are the comparison with
  /// the paper (paper_compare.hpp: clbench's cell beside the paper's, `--compare paper`)
  std::vector<PaperTable> paper;
  /// a sweep (a name in the config root's sweeps/) of which the database holds a part: the
  /// page says how many of its tasks are done (and how many of the database's tasks of it
  /// another code version expanded differently), what the rest costs at the database's
  /// rates (estimateSweep of the unfinished tasks) and how it resumes; empty: none
  std::string study;
  /// the folder of the page's figures (reportFigures of its rows and `paper`), as the page's
  /// commands name it: the page shows each figure, linked relative to the page; empty: none
  std::string plots;
  /// a results database (as the page's commands name it) whose designs the heat maps mark
  /// (markDesigns); empty: none
  std::string marks;
};

/// The code version (`version.git`) that ran every finished task of `rows` (a database
/// named `db` in the messages). Throws InvalidArgument when no task finished, when they ran
/// on more than one version, or on a build that was not committed ("-dirty", "unknown").
std::string codeVersionOf(const std::vector<nlohmann::json>& rows, const std::string& db);

/// A Markdown results page (`clbench report DB --format page`) from the rows of a results
/// database's table `tasks` and its `runs` (results_db.hpp): a header with the code
/// version of the tasks (`version.git`, and the commit where a run recorded it), the dates,
/// the cost, the latency models, the machine of each run with its render bench, the commands
/// that reproduce the page (one `sweep run` per sweep of the rows; with `options.study`, how
/// many of that sweep's tasks the database holds and how the rest resumes); the estimated cost of
/// `options.cost_sweeps` (the paper study); then the tables of buildTables (or, with
/// `options.paper`, their comparison with the paper's), the figures (with `options.plots`) and
/// one line per episode. A function of its
/// arguments and the sweep files it names (no clock, no machine), so a test can regenerate it.
/// Throws InvalidArgument when no task finished, when the finished tasks ran on more than
/// one code version (one page shows one) or on a build that was not committed ("-dirty",
/// "unknown").
std::string formatPage(const std::vector<nlohmann::json>& rows,
                       const std::vector<nlohmann::json>& runs, const PageOptions& options = {});

/// Empty when the summary columns of `rows` match what the current code writes, else what
/// differs: a column that `flattenSummary(current)` writes and the rows lack (a new or
/// renamed field), or a column of the rows that no longer reads back through
/// sim::Summary::fromJson when added to `current` (a deleted or renamed field). `current` is
/// the summary of an episode of the current build.
std::string schemaMismatch(const std::vector<nlohmann::json>& rows, const sim::Summary& current);

}  // namespace clb::sweep
