#pragma once
/// \file The paper's published simulation tables, as data (assets/paper/published_tables.yaml).
///
/// Three tables of the paper: the closed-loop tracking RMSE with the high-end and the
/// low-end IMU (6 trajectories x 3 speeds x 5 designs each) and the open-loop simulation
/// ATE (6 trajectories x 5 designs), each with its average and latency rows. Every value
/// keeps the text the paper prints ("0.23", "55.0") or its dash, and its source: the
/// table's LaTeX label and the row and column as printed.
#include <filesystem>
#include <string>
#include <vector>

namespace clb::sweep {

/// One printed value of a paper table.
struct PaperValue {
  std::string printed;  ///< as printed: a number ("0.10", "16.4"), "-" (a dash); empty: none
  double value = 0.0;   ///< the number; NaN for a dash or none
  std::string source;   ///< e.g. "tab:Nav_RMSE_High, row s1, column 0.5m/s SVO"

  bool present() const { return !printed.empty(); }
  bool dash() const { return printed == "-"; }
};

/// One of the paper's tables. Its columns are the speed groups, each with the designs
/// in the printed order: column `g * estimators.size() + d` is design d at speed g.
struct PaperTable {
  std::string label;                    ///< the LaTeX label, e.g. "tab:Nav_RMSE_High"
  std::string caption;                  ///< as printed
  std::string mode;                     ///< "closed" or "open"
  std::string imu;                      ///< clbench's IMU id; empty: the paper names none (any IMU)
  std::vector<double> speeds_mps;       ///< m/s, the speed groups
  std::vector<std::string> designs;     ///< the paper's names, e.g. "SVO"
  std::vector<std::string> estimators;  ///< clbench's estimator of each design
  std::vector<std::string> trajectories;       ///< the rows, as printed (= trajectory ids)
  std::vector<std::vector<PaperValue>> cells;  ///< [row][column]
  std::vector<PaperValue> average;             ///< per column (the "Avg." row)
  std::vector<PaperValue> latency_ms;          ///< per column, ms ("Avg. Latency")

  /// The value of (trajectory, speed, estimator); nullptr when the table has no such cell.
  const PaperValue* cell(const std::string& trajectory, double speed_mps,
                         const std::string& estimator) const;
  /// The column of (speed, estimator); -1 when the table has none.
  int column(double speed_mps, const std::string& estimator) const;
};

/// The shipped file: `paper/published_tables.yaml` under config::defaultAssetRoot().
std::filesystem::path publishedTablesFile();

/// Loads a file of published tables (the format of assets/paper/published_tables.yaml).
/// Throws ConfigError naming the file, the line and the field: unknown or missing keys, a
/// value that is neither a number nor "-", a row with the wrong number of cells, a column
/// that names no design, a mode other than closed or open.
std::vector<PaperTable> loadPaperTables(const std::filesystem::path& file);

}  // namespace clb::sweep
