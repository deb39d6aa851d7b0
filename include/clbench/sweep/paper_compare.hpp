#pragma once
/// \file clbench's tables beside the paper's (`clbench sweep report DIR --compare paper`).
///
/// Each report table (report.hpp) that has a paper table of the same loop mode and IMU
/// (paper_tables.hpp; a paper table without an IMU matches any) becomes one comparison:
/// rows are the paper's (trajectory, speed) rows, speed group by speed group, then any
/// other row of the results; columns are the paper's designs in the paper's order (each
/// design as every column of the results whose estimator it is, e.g. `gf latency=measured`
/// and `gf latency=paper`, or once with no results), then every other column of the
/// results (in the order tasks first use them), which has no paper value. A cell holds clbench's
/// mean over repeats, its spread (the smallest and the largest repeat) and the paper's value; the
/// dash rule is the report's (buildTables). Each speed group ends with the average (mean of the
/// group's non-dash cells), the failure count (dash cells of the cells run), the mean latency
/// (capture to delivery, waiting for the visual resource included) and the mean processing span
/// (the compute span of a frame, its start to its ready mark), each beside the paper's latency row,
/// which does not say which of the two it measured.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "clbench/sweep/paper_tables.hpp"
#include "clbench/sweep/report.hpp"

namespace clb::sweep {

/// A column: one column of the results (an estimator, and the values of any other sweep
/// axes: ReportTable::estimators), with the paper's design name when the paper has it.
struct ComparisonColumn {
  std::string estimator;     ///< clbench's estimator id
  std::string label;         ///< the results' column, e.g. "gf latency=paper"; the id alone
  std::string paper_design;  ///< e.g. "SVO"; empty: not a design of the paper
};

struct ComparisonCell {
  ReportCell ours;   ///< `ours.repeats == 0`: no task of the results ran this cell
  PaperValue paper;  ///< `!paper.present()`: the paper has no such cell
};

/// The summary of one column in one speed group.
struct ComparisonGroup {
  double average = 0.0;         ///< m, clbench: mean of the group's non-dash cells; NaN: none
  int cells_run = 0;            ///< clbench: cells of the group that a task ran
  int failures = 0;             ///< clbench: of them, dashes
  double latency_ms = 0.0;      ///< ms, clbench: mean latency over the group's tasks; NaN: none
  double compute_ms = 0.0;      ///< ms, clbench: mean processing span (compute_ms); NaN: none
  PaperValue paper_average;     ///< the paper's average row
  int paper_cells = 0;          ///< cells of the group the paper prints
  int paper_failures = 0;       ///< of them, dashes
  PaperValue paper_latency_ms;  ///< the paper's latency row
};

struct ComparisonTable {
  std::string label;    ///< the paper table's LaTeX label
  std::string caption;  ///< the paper table's caption
  std::string mode;     ///< "closed" or "open"
  std::string imu;      ///< the IMU of clbench's results
  std::string metric;   ///< the column of the results database (as ReportTable::metric)
  std::vector<ComparisonColumn> columns;
  std::vector<double> speeds_mps;  ///< m/s, the speed groups: the paper's, then others
  std::vector<std::pair<std::string, double>> rows;  ///< (trajectory, speed m/s), by group
  std::vector<std::vector<ComparisonCell>> cells;    ///< [row][column]
  std::vector<std::vector<ComparisonGroup>> groups;  ///< [speed group][column]
};

/// The comparisons of `ours` (buildTables) with `paper` (loadPaperTables), in the order of
/// `paper`. Throws InvalidArgument when no table of `ours` has a paper table, naming the
/// tables of both. With `rows_run_only`, only the rows and speed groups the results ran
/// (a slice of the study beside the paper's cells, as the README's main job prints), and
/// the paper's average of a group is the mean of the slice's cells, not its printed one.
std::vector<ComparisonTable> compareWithPaper(const std::vector<ReportTable>& ours,
                                              const std::vector<PaperTable>& paper,
                                              bool rows_run_only = false);

/// The comparisons as "md", "latex" or "csv" (long form: one line per cell, average,
/// failure count and latency). A cell reads "OURS (MIN-MAX) vs PAPER": clbench's mean and
/// spread, then the paper's value as printed; "-" is a dash, "n/a" a value that source
/// does not have. Throws InvalidArgument for another format.
std::string formatComparison(const std::vector<ComparisonTable>& tables, const std::string& format);

/// A scatter plot (PNG bytes, 700 x 700 px) of `table`: per cell that has a value on both
/// sides, clbench's mean (y) against the paper's value (x), coloured by column
/// (estimatorColor of the column's index), over the line y = x.
std::vector<unsigned char> renderComparisonPng(const ComparisonTable& table);

}  // namespace clb::sweep
