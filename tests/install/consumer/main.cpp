// A tiny experiment linked against the installed clbench package.
#include <cstdio>

#include <clbench/config/config.hpp>
#include <clbench/core/geometry.hpp>
#include <clbench/core/random.hpp>
#include <clbench/core/time.hpp>
#include <clbench/core/version.hpp>
#include <clbench/sim/experiment.hpp>

int main() {
  clb::RandomStreams streams(7);
  clb::Rng rng = streams.stream("consumer");
  const double g = rng.gaussian();
  const clb::RateSchedule camera(30.0);
  const clb::Vec3 phi(0.1, -0.2, 0.3);
  const double err = (clb::logSO3(clb::expSO3(phi)) - phi).norm();
  // the installed configs are found beside the installed package
  const clb::sim::Experiment e = clb::sim::loadExperiment("default");
  if (camera.at(30) != clb::kNsPerSecond || err > 1e-12 || e.trajectory.waypoints.empty()) {
    std::printf("consumer failed\n");
    return 1;
  }
  std::printf("config root: %s\n", clb::config::defaultConfigRoot().c_str());
  std::printf("consumer ok: clbench %s (%s), gaussian %.3f, trajectory %s\n",
              std::string(clb::versionString()).c_str(), std::string(clb::gitRevision()).c_str(), g,
              e.trajectory.name.c_str());
  return 0;
}
