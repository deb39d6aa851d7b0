#include "clbench/estimation/estimator_params.hpp"

namespace clb::estimation {

EstimatorParams::EstimatorParams(const EstimatorParams& other)
    : id(other.id),
      start_motion(other.start_motion),
      start_duration_s(other.start_duration_s),
      own_(other.own_ ? other.own_->clone() : nullptr),
      own_id_(other.own_id_) {}

EstimatorParams& EstimatorParams::operator=(const EstimatorParams& other) {
  if (this != &other) *this = EstimatorParams(other);
  return *this;
}

const EstimatorOwnParams& EstimatorParams::own() const {
  if (!own_ || own_id_ != id) {
    own_ = EstimatorRegistry::instance().defaultParams(id);
    own_id_ = id;
  }
  return *own_;
}

EstimatorOwnParams& EstimatorParams::own() {
  return const_cast<EstimatorOwnParams&>(std::as_const(*this).own());
}

std::unique_ptr<Estimator> EstimatorParams::create(const EstimatorContext& context) const {
  return EstimatorRegistry::instance().create(id, own(), context);
}

void EstimatorParams::visit(config::Visitor& v) {
  const EstimatorRegistry& registry = EstimatorRegistry::instance();
  v.field("id", id,
          {.doc = "registry id: truth, delayed_truth, synthetic, msckf, sliding_window, direct, "
                  "orb, gf, or one a program registers; the estimator's own fields follow",
           .required = true});
  if (v.mode() == config::VisitMode::kLoad && !registry.contains(id)) {
    std::string known;
    for (const auto& k : registry.ids()) known += (known.empty() ? "" : ", ") + k;
    v.require(false, "id", "unknown estimator '" + id + "'; known: " + known);
  }
  v.field("start_motion", start_motion,
          {.doc = "motion before the trajectory: auto (the estimator's choice), static, circle",
           .rule = config::oneOf({"auto", "static", "circle"})});
  v.field("start_duration_s", start_duration_s,
          {.unit = "s", .doc = "length of the start phase", .rule = config::inRange(0.0, 60.0)});
  if (v.mode() != config::VisitMode::kDescribe) {
    own().visit(v);
    return;
  }
  for (const std::string& k : registry.ids()) {
    if (!v.beginCase("id", k, {.doc = registry.doc(k)})) continue;
    registry.defaultParams(k)->visit(v);
    v.endCase();
  }
}

}  // namespace clb::estimation
