// clbench sweep: expand a sweep file into tasks, run them (local pool or one task of a
// Slurm array), merge results databases, report the paper's tables.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <map>
#include <optional>

#include "clbench/core/files.hpp"
#include "clbench/sweep/estimate.hpp"
#include "clbench/sweep/findings.hpp"
#include "clbench/sweep/paper_compare.hpp"
#include "clbench/sweep/report.hpp"
#include "clbench/sweep/results_db.hpp"
#include "clbench/sweep/runner.hpp"
#include "clbench/sweep/slurm.hpp"
#include "clbench/sweep/sweep.hpp"
#include "commands.hpp"

namespace clb::cli {
namespace fs = std::filesystem;
namespace {

void addList(CLI::App& sweep) {
  auto source = std::make_shared<std::string>();
  CLI::App* cmd =
      sweep.add_subcommand("list", "Print the tasks of a sweep: index, id, axis values");
  cmd->add_option("sweep", *source, "sweep name (configs/sweeps/NAME.yaml) or path")->required();
  cmd->callback([source] {
    const sweep::Sweep s = sweep::loadSweep(*source);
    for (const sweep::Task& t : s.tasks) {
      std::printf("%5d  %s  %s\n", t.index, t.id.c_str(), t.label().c_str());
    }
    std::printf("%zu tasks (sweep '%s', base experiment %s)\n", s.tasks.size(), s.spec.name.c_str(),
                s.experiment_file.string().c_str());
  });
}

void addRun(CLI::App& sweep) {
  struct Args {
    std::string source, out, shard, db;
    int jobs = 1;
    std::optional<int> task_index;
    double timeout_s = 0.0;
    bool no_progress = false;
    bool keep_recorded = false;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = sweep.add_subcommand(
      "run", "Run a sweep's tasks, one child process each; re-running resumes");
  cmd->add_option("sweep", a->source, "sweep name (configs/sweeps/NAME.yaml) or path")->required();
  cmd->add_option("--out", a->out, "sweep directory (tasks/, logs/, results.sqlite)")->required();
  cmd->add_option("--jobs,-j", a->jobs, "tasks at once")->capture_default_str();
  auto* index = cmd->add_option("--task-index", a->task_index,
                                "run only this task (e.g. $SLURM_ARRAY_TASK_ID)");
  cmd->add_option("--shard", a->shard, "run only tasks i with i % N == I, given as I/N")
      ->excludes(index);
  cmd->add_option("--timeout", a->timeout_s,
                  "per-task wall-time limit in s (0: none); a task over it is killed");
  cmd->add_option("--db", a->db, "results database (default: OUT/results.sqlite)");
  cmd->add_flag("--no-progress", a->no_progress, "no progress line");
  cmd->add_flag("--keep-recorded", a->keep_recorded,
                "a task the database records as ok or failed by this build is done, even "
                "without its run directory (a database from another machine or session)");
  cmd->callback([a] {
    const sweep::Sweep s = sweep::loadSweep(a->source);
    sweep::RunOptions o;
    o.out_dir = a->out;
    o.db = a->db;
    o.program = sweep::selfExecutable();
    o.jobs = a->jobs;
    o.timeout_s = a->timeout_s;
    o.progress = !a->no_progress;
    o.keep_recorded = a->keep_recorded;
    if (a->task_index) o.selection = {*a->task_index};
    if (!a->shard.empty())
      o.selection = sweep::shardIndices(a->shard, static_cast<int>(s.tasks.size()));
    if ((a->task_index || !a->shard.empty()) && o.selection.empty()) {
      std::printf("sweep '%s': the shard %s selects no task\n", s.spec.name.c_str(),
                  a->shard.c_str());
      return;
    }
    const sweep::RunStats st = sweep::runSweep(s, o);
    std::printf(
        "sweep '%s': %d tasks, %d skipped (complete), %d ok, %d failed, %d errors in %.1f s; "
        "results in %s\n",
        s.spec.name.c_str(), st.selected, st.skipped, st.ok, st.failed, st.errors, st.wall_s,
        (a->db.empty() ? (fs::path(a->out) / "results.sqlite").string() : a->db).c_str());
  });
}

void addMerge(CLI::App& sweep) {
  struct Args {
    std::string out;
    std::vector<std::string> inputs;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd =
      sweep.add_subcommand("merge", "Merge results databases (e.g. Slurm shards) into one");
  cmd->add_option("inputs", a->inputs, "databases to merge")->required();
  cmd->add_option("--out", a->out,
                  "database to merge into (created when missing; unchanged when the merge fails)")
      ->required();
  cmd->callback([a] {
    const std::vector<fs::path> inputs(a->inputs.begin(), a->inputs.end());
    const int written = sweep::mergeDatabases(a->out, inputs);
    std::printf("merged %zu databases into %s: %d rows written\n", inputs.size(), a->out.c_str(),
                written);
  });
}

/// The results database of `path`: a sweep directory's results.sqlite, or the file itself;
/// throws FileError ("`what`no results database") when there is none.
fs::path resultsDatabaseOf(const std::string& path, const std::string& what = "") {
  const fs::path file = fs::is_directory(path) ? fs::path(path) / "results.sqlite" : fs::path(path);
  if (!fs::is_regular_file(file)) throw FileError(file.string(), what + "no results database");
  return file;
}

/// `sweep report --compare paper`: the comparisons and their plots, computed whole before
/// any file is written.
void reportComparison(const std::vector<sweep::ReportTable>& tables, const std::string& format,
                      const std::string& out, const std::string& plots, bool rows_run_only) {
  const auto comparisons = sweep::compareWithPaper(
      tables, sweep::loadPaperTables(sweep::publishedTablesFile()), rows_run_only);
  const std::string text = sweep::formatComparison(comparisons, format);
  std::vector<std::pair<fs::path, std::vector<unsigned char>>> pngs;
  for (const sweep::ComparisonTable& t : comparisons) {
    if (plots.empty()) break;
    pngs.emplace_back(fs::path(plots) / ("compare_" + t.mode + "_" + t.imu + ".png"),
                      sweep::renderComparisonPng(t));
  }
  for (const auto& [file, png] : pngs) {
    writeFileAtomic(file, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
    std::fprintf(stderr, "wrote %s\n", file.c_str());
  }
  if (out.empty()) {
    std::cout << text;
  } else {
    writeFileAtomic(out, text);
    std::printf("wrote %s\n", out.c_str());
  }
}

void addReport(CLI::App& sweep) {
  struct Args {
    std::string dir, format = "md", out, plots, compare, study, marks;
    bool rows_run_only = false;
    double max_rmse_m = 10.0;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd =
      sweep.add_subcommand("report", "The paper's tables from a sweep directory's results");
  cmd->add_option("dir", a->dir, "sweep directory (or a results .sqlite file)")->required();
  cmd->add_option("--format", a->format,
                  "md, latex or csv: the tables; page: a Markdown results page (the tables, every "
                  "episode, and a header with the code version, the machine, its render bench "
                  "and the commands that reproduce it; docs/results.md is one)")
      ->capture_default_str()
      ->check(CLI::IsMember({"md", "latex", "csv", "page"}));
  cmd->add_option("--out", a->out, "write the tables to this file (default: standard output)");
  cmd->add_option("--plots", a->plots,
                  "also write per table a box plot (and an RMSE-latency plot when latencies vary) "
                  "and per row a path overlay (PNG) into this folder, and a drift-latency heat "
                  "map when the sweep has the axes estimator.drift_percent and "
                  "latency.constant_ms; with --format page, the page's figures (no path "
                  "overlays; with --compare, comparison scatters for the box plots), which the "
                  "page shows");
  cmd->add_option("--compare", a->compare,
                  "paper: the paper's published tables with clbench's value beside the paper's "
                  "in each cell (md, latex or csv, or as the tables of a page); --plots then "
                  "writes one comparison scatter per table")
      ->check(CLI::IsMember({"paper"}));
  cmd->add_option("--study", a->study,
                  "with --format page: a sweep of which the results are a part (e.g. "
                  "paper_closed_loop); the page says how many of its tasks are done and how the "
                  "rest resumes");
  cmd->add_option("--marks", a->marks,
                  "with --plots: a results database (or sweep directory) whose designs the "
                  "drift-latency heat maps mark at their drift and latency (say the paper "
                  "study's)");
  cmd->add_flag("--rows-run-only", a->rows_run_only,
                "with --compare: only the paper's rows (trajectory, speed) that the results ran");
  cmd->add_option("--max-rmse", a->max_rmse_m,
                  "m, mean tracking RMSE above which a cell is a navigation failure")
      ->capture_default_str();
  cmd->callback([a] {
    const fs::path db_file = resultsDatabaseOf(a->dir);
    const sweep::ResultsDb db(db_file, sweep::ResultsDb::Access::kRead);
    const auto rows = db.rows();
    const auto tables = sweep::buildTables(rows, a->max_rmse_m);
    std::vector<nlohmann::json> mark_rows;
    if (!a->marks.empty()) {
      if (a->plots.empty()) throw UsageError("--marks needs --plots (the heat maps it marks)");
      mark_rows = sweep::ResultsDb(resultsDatabaseOf(a->marks, "--marks: "),
                                   sweep::ResultsDb::Access::kRead)
                      .rows();
    }
    if (a->rows_run_only && a->compare.empty())
      throw UsageError("--rows-run-only needs --compare paper");
    if (!a->study.empty() && a->format != "page") throw UsageError("--study needs --format page");
    if (!a->compare.empty() && a->format != "page") {
      reportComparison(tables, a->format, a->out, a->plots, a->rows_run_only);
      return;
    }
    if (a->rows_run_only) throw UsageError("--rows-run-only prints tables, not a page");
    std::string text;
    std::vector<sweep::PaperTable> paper;  // a page's comparison with the paper
    if (a->format == "page") {
      sweep::PageOptions page{.db = a->dir,
                              .page = a->out.empty() ? std::string("PAGE.md") : a->out,
                              .max_rmse_m = a->max_rmse_m,
                              .plots = a->plots,
                              .marks = a->marks};
      if (!a->compare.empty() || !a->study.empty()) {
        // a page of the study: its own tables, no estimate of the study's cost
        page.cost_sweeps.clear();
        page.test = "Docs.GeneratedPagesMatchTheirCommands";
        if (!a->study.empty()) page.title = "Results: " + a->study;
        page.study = a->study;
        if (!a->compare.empty()) page.paper = sweep::loadPaperTables(sweep::publishedTablesFile());
      }
      text = sweep::formatPage(rows, db.runs(), page);
      paper = page.paper;
    } else {
      text = sweep::formatTables(tables, a->format);
    }
    const std::vector<sweep::ReportFigure> figures =
        a->plots.empty() ? std::vector<sweep::ReportFigure>{}
                         : sweep::reportFigures(rows, paper, a->max_rmse_m, mark_rows);
    for (const sweep::ReportFigure& f : figures) {
      const fs::path file = fs::path(a->plots) / f.file;
      writeFileAtomic(file,
                      std::string_view(reinterpret_cast<const char*>(f.png.data()), f.png.size()));
      std::fprintf(stderr, "wrote %s\n", file.c_str());
    }
    // a page's figures are its tables'; a report also draws each row's paths, where the
    // database's run directories are at hand
    for (const sweep::ReportTable& t : tables) {
      if (a->plots.empty() || a->format == "page") break;
      const std::string stem = t.mode + "_" + t.imu;
      for (std::size_t r = 0; r < t.rows.size(); ++r) {
        const auto& cells = t.cells[r];
        if (std::none_of(cells.begin(), cells.end(),
                         [](const sweep::ReportCell& c) { return c.values > 0; }))
          continue;
        char speed[16];
        std::snprintf(speed, sizeof speed, "%.1f", t.rows[r].second);
        const fs::path overlay =
            fs::path(a->plots) / ("paths_" + stem + "_" + t.rows[r].first + "_" + speed + ".png");
        // a database without its run directories (say one kept under docs/results) has no paths
        std::string png;
        try {
          png = sweep::renderPathOverlayPng(rows, t, r, db_file.parent_path());
        } catch (const InvalidArgument& e) {
          std::fprintf(stderr, "skipped %s: %s\n", overlay.c_str(), e.what());
          continue;
        }
        writeFileAtomic(overlay, png);
        std::fprintf(stderr, "wrote %s\n", overlay.c_str());
      }
    }
    if (a->out.empty()) {
      std::cout << text;
    } else {
      writeFileAtomic(a->out, text);
      std::printf("wrote %s\n", a->out.c_str());
    }
  });
}

void addStatus(CLI::App& sweep) {
  struct Args {
    std::string source, out, db;
    bool require_complete = false;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd =
      sweep.add_subcommand("status", "Where each task of a sweep stands in its results database");
  cmd->add_option("sweep", a->source, "sweep name (configs/sweeps/NAME.yaml) or path")->required();
  cmd->add_option("--out", a->out, "sweep directory (reads OUT/results.sqlite)")->required();
  cmd->add_option("--db", a->db, "results database (default: OUT/results.sqlite)");
  cmd->add_flag("--require-complete", a->require_complete, "exit 1 unless every task is ok");
  cmd->callback([a] {
    const sweep::Sweep s = sweep::loadSweep(a->source);
    const fs::path db_file = a->db.empty() ? fs::path(a->out) / "results.sqlite" : fs::path(a->db);
    std::vector<nlohmann::json> rows;
    if (fs::exists(db_file))
      rows = sweep::ResultsDb(db_file, sweep::ResultsDb::Access::kRead).rows();
    std::map<std::string, int> counts;
    for (const sweep::TaskState& t :
         sweep::taskStates(s, rows, a->out, sweep::databaseInUse(db_file))) {
      ++counts[t.status];
      std::printf("%5d  %s  %-11s %-12s %7.1f s  %s%s%s\n", t.index, t.id.c_str(), t.status.c_str(),
                  t.host.c_str(), t.wall_s, t.label.c_str(), t.failure.empty() ? "" : "  : ",
                  t.failure.c_str());
    }
    const int ok = counts["ok"];
    const int total = static_cast<int>(s.tasks.size());
    std::printf(
        "%d tasks: %d ok, %d failed, %d errors, %d running, %d interrupted, %d incomplete, %d "
        "missing (%s)\n",
        total, ok, counts["failed"], counts["error"], counts["running"], counts["interrupted"],
        counts["incomplete"], counts["missing"], db_file.c_str());
    if (a->require_complete && ok != total) {
      throw Error("sweep '" + s.spec.name + "': " + std::to_string(total - ok) + " of " +
                  std::to_string(total) + " tasks are not ok in " + db_file.string());
    }
  });
}

void addEstimate(CLI::App& sweep) {
  struct Args {
    std::string source, from;
    int jobs = 1;
    bool remaining = false;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = sweep.add_subcommand(
      "estimate",
      "What a sweep will cost: its tasks' planned simulated time times each estimator's wall "
      "time per simulated second in a results database of earlier runs on this machine");
  cmd->add_option("sweep", a->source, "sweep name (configs/sweeps/NAME.yaml) or path")->required();
  cmd->add_option("--from", a->from,
                  "results database of earlier runs, or a sweep directory (its results.sqlite)")
      ->required();
  cmd->add_option("--jobs,-j", a->jobs, "tasks at once")
      ->check(CLI::Range(1, 4096))
      ->capture_default_str();
  cmd->add_flag("--remaining", a->remaining,
                "only the tasks the database does not record as finished (ok or failed, by task "
                "id): what `sweep run --db FROM --keep-recorded` has left to run");
  cmd->callback([a] {
    const sweep::Sweep s = sweep::loadSweep(a->source);
    const fs::path db = resultsDatabaseOf(a->from, "sweep estimate --from: ");
    const auto rows = sweep::ResultsDb(db, sweep::ResultsDb::Access::kRead).rows();
    const auto which =
        a->remaining ? sweep::EstimateTasks::kUnfinished : sweep::EstimateTasks::kAll;
    std::fputs(sweep::formatEstimate(sweep::estimateSweep(s, rows, which), a->jobs).c_str(),
               stdout);
  });
}

void addSlurm(CLI::App& sweep) {
  struct Args {
    std::string source, out;
    int array_limit = 0;
    double timeout_s = 0.0;
    std::vector<std::string> sbatch;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = sweep.add_subcommand(
      "slurm", "Write an sbatch job-array script that runs the sweep, one task per element");
  cmd->add_option("sweep", a->source, "sweep name (configs/sweeps/NAME.yaml) or path")->required();
  cmd->add_option("--out", a->out, "sweep directory, on a file system every node sees")->required();
  cmd->add_option("--array-limit", a->array_limit,
                  "at most this many elements at once (0: no limit)");
  cmd->add_option("--timeout", a->timeout_s, "per-task wall-time limit in s passed to sweep run");
  cmd->add_option("--sbatch", a->sbatch,
                  "extra sbatch option, e.g. --sbatch=--time=02:00:00 (repeatable)");
  cmd->callback([a] {
    const sweep::Sweep s = sweep::loadSweep(a->source);
    sweep::SlurmOptions o;
    o.program = sweep::selfExecutable();
    o.sweep_file = s.file;
    o.out_dir = fs::absolute(a->out).lexically_normal();
    o.job_name = "clbench-" + s.spec.name;
    o.task_count = static_cast<int>(s.tasks.size());
    o.array_limit = a->array_limit;
    o.timeout_s = a->timeout_s;
    o.sbatch = a->sbatch;
    const std::string script = sweep::slurmScript(o);
    fs::create_directories(o.out_dir / "slurm");
    fs::create_directories(o.out_dir / "shards");
    const fs::path file = o.out_dir / "sweep.sbatch";
    writeFileAtomic(file, script);
    fs::permissions(file, fs::perms::owner_exec, fs::perm_options::add);
    std::printf("wrote %s (%d array elements)\nsubmit:    sbatch %s\nafterwards: %s\n",
                file.c_str(), o.task_count, file.c_str(), sweep::slurmMergeCommand(o).c_str());
  });
}

void addFindings(CLI::App& app) {
  struct Args {
    std::string measured, paper_latency, open_loop, latency_sweep, surface, out;
    double max_rmse_m = 10.0;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "findings",
      "The paper's findings, each a rule put through the paper's cells and clbench's results, "
      "with its verdict (a Markdown page)");
  cmd->add_option("--measured", a->measured,
                  "results database of the closed-loop matrix under measured latency "
                  "(paper_closed_loop)");
  cmd->add_option("--paper-latency", a->paper_latency,
                  "results database of the closed-loop matrix under the paper's latency "
                  "(paper_closed_loop_paper_latency)");
  cmd->add_option("--open-loop", a->open_loop,
                  "results database of the open-loop table (paper_open_loop)");
  cmd->add_option("--latency-sweep", a->latency_sweep,
                  "results database of the designs at constant latencies (drift_latency_designs)");
  cmd->add_option("--surface", a->surface,
                  "results database of the synthetic drift-latency surface "
                  "(drift_latency_synthetic)");
  cmd->add_option("--out", a->out, "the page to write (default: standard output)");
  cmd->add_option("--max-rmse", a->max_rmse_m,
                  "m, mean tracking RMSE above which a cell is a navigation failure")
      ->capture_default_str();
  cmd->callback([a] {
    sweep::FindingsInputs in{.paper = sweep::loadPaperTables(sweep::publishedTablesFile()),
                             .max_rmse_m = a->max_rmse_m,
                             .page = a->out.empty() ? std::string("PAGE.md") : a->out};
    const auto load = [](const std::string& db, const char* flag) {
      sweep::FindingsSource source{.db = db};
      if (db.empty()) return source;
      if (!fs::is_regular_file(db))
        throw FileError(db, std::string(flag) + ": no results database");
      source.rows = sweep::ResultsDb(db, sweep::ResultsDb::Access::kRead).rows();
      return source;
    };
    in.measured = load(a->measured, "--measured");
    in.paper_latency = load(a->paper_latency, "--paper-latency");
    in.open_loop = load(a->open_loop, "--open-loop");
    in.latency_sweep = load(a->latency_sweep, "--latency-sweep");
    in.surface = load(a->surface, "--surface");
    const std::string text = sweep::formatFindings(in);
    if (a->out.empty()) {
      std::cout << text;
    } else {
      writeFileAtomic(a->out, text);
      std::printf("wrote %s\n", a->out.c_str());
    }
  });
}

}  // namespace

void addSweepCommands(CLI::App& app) {
  CLI::App* sweep = app.add_subcommand(
      "sweep", "Benchmark matrices: list, run (local pool or Slurm task), merge, report");
  sweep->require_subcommand(1);
  addList(*sweep);
  addStatus(*sweep);
  addEstimate(*sweep);
  addRun(*sweep);
  addMerge(*sweep);
  addReport(*sweep);
  addReport(app);  // also as `clbench report DIR`, the name the paper study uses
  addFindings(app);
  addSlurm(*sweep);
}

}  // namespace clb::cli
