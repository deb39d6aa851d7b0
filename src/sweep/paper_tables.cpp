#include "clbench/sweep/paper_tables.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <set>

#include "clbench/config/config.hpp"
#include "clbench/core/error.hpp"

namespace clb::sweep {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// The number `text` prints, or NaN when it is not one finite non-negative number.
double printedNumber(const std::string& text) {
  double x = kNaN;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, x);
  if (ec != std::errc() || ptr != end || !std::isfinite(x) || x < 0.0) return kNaN;
  return x;
}

bool isPrinted(const std::string& text) { return text == "-" || !std::isnan(printedNumber(text)); }

// The file's schema: what the YAML holds, before it becomes PaperTables.
struct DesignSpec {
  std::string paper;
  std::string estimator;
  void visit(config::Visitor& v) {
    v.field("paper", paper, {.doc = "the design's column name in the paper", .required = true});
    v.field("estimator", estimator,
            {.doc = "clbench's estimator id of the design", .required = true});
  }
};

struct RowSpec {
  std::string row;
  std::vector<std::string> cells;
  void visit(config::Visitor& v) {
    v.field("row", row, {.doc = "the row's name as printed", .required = true});
    v.field("cells", cells,
            {.doc = "the values as printed, a number or \"-\", speed group by speed group",
             .required = true});
    for (std::size_t i = 0; i < cells.size(); ++i) {
      v.require(isPrinted(cells[i]), "cells",
                "item " + std::to_string(i) + " '" + cells[i] +
                    "' is neither a non-negative number nor \"-\" (the paper's dash)");
    }
  }
};

struct TableSpec {
  std::string label;
  std::string caption;
  std::string mode;
  std::string imu;
  std::vector<std::string> speed_headers;
  std::vector<double> speeds_mps;
  std::vector<std::string> columns;
  std::vector<RowSpec> rows;
  RowSpec average;
  RowSpec latency_ms;

  void visit(config::Visitor& v, const std::vector<DesignSpec>& designs) {
    v.field("label", label, {.doc = "the table's LaTeX label", .required = true});
    v.field("caption", caption, {.doc = "the table's caption as printed", .required = true});
    v.field("mode", mode,
            {.doc = "the loop mode", .rule = config::oneOf({"closed", "open"}), .required = true});
    v.field("imu", imu, {.doc = "clbench's IMU id; absent: the paper names none"});
    v.field("speed_headers", speed_headers,
            {.doc = "the speed groups' headers as printed (\"\" where none)", .required = true});
    v.field("speeds_mps", speeds_mps,
            {.unit = "m/s",
             .doc = "the speed of each group",
             .rule = config::positive(),
             .required = true});
    v.field("columns", columns,
            {.doc = "the design names of each speed group, as printed", .required = true});
    v.field("rows", rows, {.doc = "the trajectory rows", .required = true});
    v.field("average", average, {.doc = "the average row", .required = true});
    v.field("latency_ms", latency_ms, {.unit = "ms", .doc = "the latency row", .required = true});

    v.require(!speeds_mps.empty() && speed_headers.size() == speeds_mps.size(), "speed_headers",
              "needs one header per speed of speeds_mps (" + std::to_string(speeds_mps.size()) +
                  "), has " + std::to_string(speed_headers.size()));
    for (const std::string& c : columns) {
      const bool known = std::any_of(designs.begin(), designs.end(),
                                     [&](const DesignSpec& d) { return d.paper == c; });
      v.require(known, "columns", "'" + c + "' is not the paper name of one of the designs");
    }
    v.require(!columns.empty() &&
                  std::set<std::string>(columns.begin(), columns.end()).size() == columns.size(),
              "columns", "must name each design once");
    v.require(!rows.empty(), "rows", "must list the table's rows");
    for (std::size_t i = 0; i < rows.size(); ++i) {
      for (std::size_t j = 0; j < i; ++j) {
        v.require(rows[i].row != rows[j].row, "rows[" + std::to_string(i) + "].row",
                  "the row '" + rows[i].row + "' is given twice");
      }
    }
    const std::size_t n = speeds_mps.size() * columns.size();
    const auto checkCount = [&](const RowSpec& r, const std::string& key) {
      v.require(r.cells.size() == n, key,
                "row '" + r.row + "' has " + std::to_string(r.cells.size()) +
                    " cells; the table has " + std::to_string(n) + " columns (" +
                    std::to_string(speeds_mps.size()) + " speeds x " +
                    std::to_string(columns.size()) + " designs)");
    };
    for (std::size_t i = 0; i < rows.size(); ++i)
      checkCount(rows[i], "rows[" + std::to_string(i) + "].cells");
    checkCount(average, "average.cells");
    checkCount(latency_ms, "latency_ms.cells");
  }
};

struct FileSpec {
  std::vector<DesignSpec> designs;
  std::vector<TableSpec> tables;

  void visit(config::Visitor& v) {
    v.field("designs", designs, {.doc = "the paper's designs", .required = true});
    for (std::size_t i = 0; i < designs.size(); ++i) {
      for (std::size_t j = 0; j < i; ++j) {
        v.require(
            designs[i].paper != designs[j].paper && designs[i].estimator != designs[j].estimator,
            "designs",
            "item " + std::to_string(i) +
                " repeats the paper name or the "
                "estimator of item " +
                std::to_string(j));
      }
    }
    // tables by hand: each table's visit checks its columns against the designs
    std::size_t size = tables.size();
    if (!v.beginList("tables", size, {.doc = "the paper's tables", .required = true})) return;
    if (v.mode() == config::VisitMode::kLoad) tables.assign(size, TableSpec{});
    for (std::size_t i = 0; i < tables.size(); ++i) {
      v.beginElement(i);
      tables[i].visit(v, designs);
      v.endElement();
    }
    v.endList();
    for (std::size_t i = 0; i < tables.size(); ++i) {
      for (std::size_t j = 0; j < i; ++j) {
        v.require(tables[i].label != tables[j].label, "tables",
                  "the label '" + tables[i].label + "' is given twice");
      }
    }
  }
};

PaperValue paperValue(const std::string& printed, std::string source) {
  return {.printed = printed, .value = printedNumber(printed), .source = std::move(source)};
}

}  // namespace

int PaperTable::column(double speed_mps, const std::string& estimator) const {
  const auto s = std::find(speeds_mps.begin(), speeds_mps.end(), speed_mps);
  const auto e = std::find(estimators.begin(), estimators.end(), estimator);
  if (s == speeds_mps.end() || e == estimators.end()) return -1;
  return static_cast<int>(static_cast<std::size_t>(s - speeds_mps.begin()) * estimators.size() +
                          static_cast<std::size_t>(e - estimators.begin()));
}

const PaperValue* PaperTable::cell(const std::string& trajectory, double speed_mps,
                                   const std::string& estimator) const {
  const auto r = std::find(trajectories.begin(), trajectories.end(), trajectory);
  const int c = column(speed_mps, estimator);
  if (r == trajectories.end() || c < 0) return nullptr;
  return &cells[static_cast<std::size_t>(r - trajectories.begin())][static_cast<std::size_t>(c)];
}

std::filesystem::path publishedTablesFile() {
  return config::defaultAssetRoot() / "paper" / "published_tables.yaml";
}

std::vector<PaperTable> loadPaperTables(const std::filesystem::path& file) {
  FileSpec spec;
  config::loadFile(file, [&spec](config::Visitor& v) { spec.visit(v); });
  std::vector<PaperTable> out;
  for (const TableSpec& t : spec.tables) {
    PaperTable p{.label = t.label,
                 .caption = t.caption,
                 .mode = t.mode,
                 .imu = t.imu,
                 .speeds_mps = t.speeds_mps,
                 .designs = t.columns};
    for (const std::string& c : t.columns) {
      const auto d = std::find_if(spec.designs.begin(), spec.designs.end(),
                                  [&](const DesignSpec& x) { return x.paper == c; });
      p.estimators.push_back(d->estimator);
    }
    // "tab:Nav_RMSE_High, row s1, column 0.5m/s SVO"
    const auto columnName = [&](std::size_t c) {
      const std::string& header = t.speed_headers[c / t.columns.size()];
      return (header.empty() ? std::string() : header + " ") + t.columns[c % t.columns.size()];
    };
    const auto valuesOf = [&](const RowSpec& r) {
      std::vector<PaperValue> values;
      for (std::size_t c = 0; c < r.cells.size(); ++c)
        values.push_back(
            paperValue(r.cells[c], t.label + ", row " + r.row + ", column " + columnName(c)));
      return values;
    };
    for (const RowSpec& r : t.rows) {
      p.trajectories.push_back(r.row);
      p.cells.push_back(valuesOf(r));
    }
    p.average = valuesOf(t.average);
    p.latency_ms = valuesOf(t.latency_ms);
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace clb::sweep
