// clbench world map: the floor plan of a world from above.
#include <iostream>
#include <memory>

#include "clbench/core/files.hpp"
#include "clbench/sim/experiment.hpp"
#include "clbench/world/floor_map.hpp"
#include "clbench/world/world.hpp"
#include "commands.hpp"

namespace clb::cli {

void addWorldCommands(CLI::App& app) {
  CLI::App* group = app.add_subcommand("world", "Inspect worlds");
  group->require_subcommand(1);
  struct Args {
    std::string experiment = "default";
    std::string world;
    std::string trajectory;
    std::string out;
    double px_per_m = 20.0;
  };
  auto a = std::make_shared<Args>();
  CLI::App* map = group->add_subcommand(
      "map",
      "Draw the floor plan from above (walls gray, props red), optionally with a trajectory's "
      "waypoint polyline mapped to the world (blue, start green)");
  map->add_option("--world", a->world, "world name or path; default: the experiment's");
  map->add_option("--trajectory", a->trajectory, "trajectory name or path whose waypoints to draw");
  map->add_option("--experiment", a->experiment, "experiment that supplies the defaults")
      ->capture_default_str();
  map->add_option("--out", a->out, "output PNG file")->required();
  map->add_option("--px-per-m", a->px_per_m, "scale")
      ->check(CLI::Range(1.0, 200.0))
      ->capture_default_str();
  map->callback([a] {
    std::vector<std::string> overrides;
    if (!a->world.empty()) overrides.push_back("world=" + a->world);
    if (!a->trajectory.empty()) overrides.push_back("trajectory=" + a->trajectory);
    const sim::Experiment e = sim::loadExperiment(a->experiment, overrides);
    const world::World w = world::buildWorld(e.world);
    const std::vector<Vec2> path =
        a->trajectory.empty() ? std::vector<Vec2>{} : world::waypointPolylineWorld(e.trajectory);
    writeFileAtomic(a->out, world::floorMapPng(w, path, a->px_per_m));
    std::cout << "wrote " << a->out << "\n";
  });
}

}  // namespace clb::cli
