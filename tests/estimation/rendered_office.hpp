#pragma once
// Test helper: the rendered office of the reference setup and its stereo camera, from the
// shipped configs (configs/worlds/office.yaml, configs/cameras/stereo_vi.yaml).
#include <memory>
#include <string>

#include "clbench/config/config.hpp"
#include "clbench/sensors/camera.hpp"
#include "clbench/render/renderer.hpp"
#include "clbench/world/world.hpp"

namespace clb::testing {

struct RenderedOffice {
  sensors::CameraParams camera;
  world::World world;
  std::unique_ptr<render::Renderer> renderer;
  RenderedOffice() {
    const std::string configs = std::string(CLBENCH_SOURCE_DIR) + "/configs";
    world::WorldSpec spec;
    config::loadFile(configs + "/worlds/office.yaml", spec);
    config::loadFile(configs + "/cameras/stereo_vi.yaml", camera);
    world = world::buildWorld(spec);
    renderer = std::make_unique<render::Renderer>(world, camera);
  }
};

}  // namespace clb::testing
