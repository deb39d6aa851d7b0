#include "clbench/sweep/findings.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "clbench/core/error.hpp"
#include "clbench/sweep/paper_tables.hpp"

namespace clb::sweep {
namespace {

const std::vector<std::string> kTrajectories{"s1", "s2", "m1", "m2", "l1", "l2"};
const std::vector<double> kSpeeds{0.5, 1.0, 1.5};

nlohmann::json row(const std::string& mode, const std::string& imu, const std::string& trajectory,
                   double speed, const std::string& estimator, double rmse, double latency_ms) {
  return {{"task_status", rmse > 10.0 ? "failed" : "ok"},
          {"mode", mode},
          {"imu", imu},
          {"trajectory", trajectory},
          {"speed_mps", speed},
          {"estimator", estimator},
          {"tracking.rmse_m", rmse},
          {"estimation.aligned_rmse_m", rmse},
          {"latency_ms.mean", latency_ms},
          {"version.git", "0123456789ab"}};
}

/// A closed-loop matrix of both IMUs in which gf is best and direct second, orb fails in 3
/// cells per IMU and sliding_window in 6, and every design does worse with the MPU6000.
std::vector<nlohmann::json> closedMatrix() {
  struct Design {
    const char* id;
    double rmse;
    int failures;  // per IMU, the first cells
    double latency_ms;
  };
  const std::vector<Design> designs{{"direct", 0.20, 0, 2.0},
                                    {"msckf", 0.30, 0, 10.0},
                                    {"gf", 0.10, 0, 9.0},
                                    {"orb", 0.15, 3, 12.0},
                                    {"sliding_window", 0.25, 6, 40.0}};
  std::vector<nlohmann::json> out;
  for (const char* imu : {"adis16448", "mpu6000"}) {
    const double worse = std::string(imu) == "mpu6000" ? 0.05 : 0.0;
    for (const Design& d : designs) {
      int cell = 0;
      for (double speed : kSpeeds) {
        for (const std::string& t : kTrajectories) {
          const double rmse = cell++ < d.failures ? 12.0 : d.rmse + worse;
          out.push_back(row("closed", imu, t, speed, d.id, rmse, d.latency_ms));
        }
      }
    }
  }
  return out;
}

FindingsInputs inputs() {
  return {.paper = loadPaperTables(publishedTablesFile()),
          .measured = {.db = "docs/results/m.db", .rows = closedMatrix()},
          .page = "docs/results/f.md"};
}

/// The verdict line of `regime` in finding `n` ("## n. ...") of `page`.
std::string verdictOf(const std::string& page, int n, const std::string& regime) {
  const auto at = page.find("## " + std::to_string(n) + ". ");
  EXPECT_NE(at, std::string::npos) << "no finding " << n;
  const auto next = page.find("\n## ", at + 1);
  const std::string section = page.substr(at, next == std::string::npos ? next : next - at);
  const auto line = section.find("- " + regime + ": ");
  EXPECT_NE(line, std::string::npos) << "no verdict of " << regime << " in\n" << section;
  return section.substr(line, section.find('\n', line) - line);
}

TEST(DesignScores, CountFailuresAndAverageTheRestOnBothSides) {
  const FindingsInputs in = inputs();
  const auto tables = compareWithPaper(buildTables(in.measured.rows), in.paper);
  ASSERT_EQ(tables.size(), 2u);
  const auto ours = designScores(tables[0], false);
  ASSERT_EQ(ours.size(), 5u);
  EXPECT_EQ(ours[3].design, "ORB");
  EXPECT_EQ(ours[3].cells, 18);
  EXPECT_EQ(ours[3].failures, 3);
  EXPECT_NEAR(ours[3].mean, 0.15, 1e-12);
  EXPECT_NEAR(ours[3].latency_ms, 12.0, 1e-12);
  // the paper's ADIS16448 table: GF has one dash (l1 at 0.5 m/s), VINS its latency row
  const auto paper = designScores(tables[0], true);
  EXPECT_EQ(paper[2].design, "GF");
  EXPECT_EQ(paper[2].cells, 18);
  EXPECT_EQ(paper[2].failures, 1);
  EXPECT_NEAR(paper[4].latency_ms, (55.0 + 73.9 + 64.1) / 3.0, 1e-9);
  // ranked by failures: fewest first, then the mean; a design without cells last
  const auto r = rankedByFailures(ours);
  EXPECT_EQ(r[0].design, "GF");
  EXPECT_EQ(r[1].design, "SVO");
  EXPECT_EQ(r[2].design, "MSC");
  EXPECT_EQ(r[4].design, "VINS");
  std::vector<DesignScore> with_empty = ours;
  with_empty[2].cells = 0;
  with_empty[2].failures = 0;
  EXPECT_EQ(rankedByFailures(with_empty).back().design, "GF");
  // the penalised mean: orb's 3 failures count 10 m each, so it ranks below msckf
  const auto penalised = designScores(tables[0], false, 10.0);
  EXPECT_NEAR(penalised[3].penalised_mean, (15 * 0.15 + 3 * 10.0) / 18, 1e-12);
  EXPECT_TRUE(std::isnan(ours[3].penalised_mean));
  const auto p = rankedByPenalisedMean(penalised);
  EXPECT_EQ(p[2].design, "MSC");
  EXPECT_EQ(p[3].design, "ORB");
  // the paper's own ADIS16448 table: GF, then SVO (MSC never fails there but averages 1.7 m)
  const auto paper_ranked = rankedByPenalisedMean(designScores(tables[0], true, 10.0));
  EXPECT_EQ(paper_ranked[0].design, "GF");
  EXPECT_EQ(paper_ranked[1].design, "SVO");
}

TEST(Findings, VerdictsFollowTheRulesOnBothSides) {
  const std::string page = formatFindings(inputs());
  EXPECT_TRUE(page.starts_with("# The paper's findings, checked\n")) << page;
  EXPECT_NE(page.find("<!-- Generated by `clbench findings --measured docs/results/m.db --out "
                      "docs/results/f.md`;"),
            std::string::npos)
      << page;
  // 1: gf first and direct second with both IMUs, as in the paper's tables
  EXPECT_EQ(verdictOf(page, 1, "clbench, measured latency"),
            "- clbench, measured latency: **reproduced**: adis16448: clbench ranks GF, then SVO; "
            "the paper GF, then SVO; mpu6000: clbench ranks GF, then SVO; the paper GF, then SVO");
  // no results under the paper's latency: open
  EXPECT_NE(verdictOf(page, 1, "clbench, the paper's latency").find("**open**"), std::string::npos);
  // 2: orb (6) and sliding_window (12) fail more than each other design (0)
  EXPECT_NE(verdictOf(page, 2, "clbench, measured latency").find("**reproduced**"),
            std::string::npos);
  EXPECT_NE(page.find("| ORB | "), std::string::npos);
  // 3: worse with the MPU6000, design by design, against the paper's direction
  const std::string imu = verdictOf(page, 3, "clbench, measured latency");
  EXPECT_NE(imu.find("MSC worse with the MPU6000"), std::string::npos) << imu;
  // 4 and 5: their sweeps were not given
  EXPECT_NE(verdictOf(page, 4, "clbench").find("**open**: the latency sweep has not run"),
            std::string::npos);
  EXPECT_NE(verdictOf(page, 5, "clbench, measured latency").find("**open**"), std::string::npos);
  EXPECT_EQ(page, formatFindings(inputs()));
}

TEST(Findings, AFindingIsOpenWhileADesignLacksCellsAndNotReproducedWhenItDisagrees) {
  FindingsInputs in = inputs();
  // msckf has not run one cell with the ADIS16448
  auto& rows = in.measured.rows;
  rows.erase(std::find_if(rows.begin(), rows.end(), [](const nlohmann::json& r) {
    return r["estimator"] == "msckf" && r["imu"] == "adis16448";
  }));
  const std::string open = verdictOf(formatFindings(in), 1, "clbench, measured latency");
  EXPECT_NE(open.find("**open**: adis16448: cells not yet run: MSC (17 of 18)"), std::string::npos)
      << open;
  // orb best: the ranking disagrees with the paper's
  in = inputs();
  for (nlohmann::json& r : in.measured.rows) {
    if (r["estimator"] == "orb") {
      r["tracking.rmse_m"] = 0.05;
      r["task_status"] = "ok";
    }
  }
  const std::string page = formatFindings(in);
  const std::string best = verdictOf(page, 1, "clbench, measured latency");
  EXPECT_NE(best.find("**not reproduced**: adis16448: clbench ranks ORB, then GF"),
            std::string::npos)
      << best;
  // ORB no longer fails: the rule of finding 2 no longer holds for clbench
  EXPECT_NE(verdictOf(page, 2, "clbench, measured latency").find("**not reproduced**"),
            std::string::npos);
}

TEST(Findings, LatencySweepAndOpenLoopRankings) {
  FindingsInputs in = inputs();
  // the designs at constant latencies 0 and 100 ms: gf worse at 100 ms, direct better
  for (const char* imu : {"adis16448", "mpu6000"}) {
    for (const char* t : {"s1", "m1"}) {
      for (int latency : {0, 100}) {
        for (const char* est : {"gf", "direct"}) {
          const double rmse =
              std::string(est) == "gf" ? 0.1 + 0.001 * latency : 0.3 - 0.001 * latency;
          nlohmann::json r = row("closed", imu, t, 1.0, est, rmse, latency + 1.0);
          r["axis.latency.constant_ms"] = std::to_string(latency);
          in.latency_sweep.rows.push_back(r);
        }
      }
    }
  }
  in.latency_sweep.db = "docs/results/l.db";
  // the open loop: gf the lowest ATE, sliding_window the highest; direct the lowest latency
  const std::vector<std::pair<const char*, double>> ate{
      {"direct", 0.3}, {"msckf", 0.2}, {"gf", 0.1}, {"orb", 0.25}, {"sliding_window", 0.4}};
  for (const auto& [est, a] : ate) {
    for (const std::string& t : kTrajectories) {
      in.open_loop.rows.push_back(row("open", "adis16448", t, 1.0, est, a,
                                      std::string(est) == "direct" ? 2.0 : 10.0 + 10 * a));
    }
  }
  in.open_loop.db = "docs/results/o.db";
  const std::string page = formatFindings(in);
  const std::string latency = verdictOf(page, 4, "clbench");
  EXPECT_NE(latency.find("**partly reproduced**"), std::string::npos) << latency;
  EXPECT_NE(latency.find("gf with the adis16448: hurts"), std::string::npos) << latency;
  EXPECT_NE(latency.find("direct with the adis16448: does not hurt"), std::string::npos) << latency;
  const std::string open = verdictOf(page, 5, "clbench, measured latency");
  EXPECT_NE(open.find("**reproduced**: ATE GF < MSC < ORB < SVO < VINS"), std::string::npos)
      << open;
  EXPECT_NE(open.find("latency SVO < GF < MSC < ORB < VINS"), std::string::npos) << open;
}

// the two closed-loop regimes compared cell for cell on the cells both ran: a partial
// paper-latency matrix is compared with the measured matrix's same cells only
TEST(Findings, TheTwoRegimesAreComparedOnTheCellsBothRan) {
  FindingsInputs in = inputs();
  for (const nlohmann::json& r : closedMatrix()) {
    if (r["imu"] != "adis16448" || r["trajectory"] != "s1") continue;  // 3 cells per design
    nlohmann::json p = r;
    if (p["estimator"] == "gf") p["tracking.rmse_m"] = p["tracking.rmse_m"].get<double>() + 0.1;
    p["latency_ms.mean"] = 30.0;
    in.paper_latency.rows.push_back(p);
  }
  in.paper_latency.db = "docs/results/p.db";
  const std::string page = formatFindings(in);
  // gf: 3 cells, none failed, its RMSE higher in all three under the paper's latency
  EXPECT_NE(page.find("| GF | adis16448 | 3 | 0 / 0 | 9.0 / 30.0 | 0.100 / 0.200 | 3 of 3 |\n"),
            std::string::npos)
      << page;
  // orb failed in s1 at 0.5 m/s in both (its first cell): two cells left, the same values
  EXPECT_NE(page.find("| ORB | adis16448 | 3 | 1 / 1 | 12.0 / 30.0 | 0.150 / 0.150 | 0 of 2 |\n"),
            std::string::npos)
      << page;
  // no MPU6000 cells under the paper's latency: no row
  EXPECT_EQ(page.find("| GF | mpu6000 | "), std::string::npos) << page;
}

TEST(Findings, RefusesNoResultsAndMixedBuildsInOneDatabase) {
  FindingsInputs in = inputs();
  in.measured = {};
  EXPECT_THROW(formatFindings(in), InvalidArgument);
  in = inputs();
  in.measured.rows[0]["version.git"] = "0123456789ab-dirty";
  EXPECT_THROW(formatFindings(in), InvalidArgument);
}

}  // namespace
}  // namespace clb::sweep
