#pragma once
/// \file The experiment part `estimator` (configs/estimators/): which estimator runs, its
/// start phase, and that estimator's own parameters, in one map.
#include <memory>
#include <string>

#include "clbench/config/visitor.hpp"
#include "clbench/estimation/estimator_registry.hpp"

namespace clb::estimation {

class EstimatorParams {
 public:
  std::string id = "delayed_truth";
  std::string start_motion = "auto";
  double start_duration_s = 10.0;

  EstimatorParams() = default;
  EstimatorParams(const EstimatorParams& other);
  EstimatorParams& operator=(const EstimatorParams& other);
  EstimatorParams(EstimatorParams&&) = default;
  EstimatorParams& operator=(EstimatorParams&&) = default;

  /// The parameters of the estimator `id` names: its registered defaults until a file or
  /// an override sets them. Loading a new `id` starts from that estimator's defaults.
  const EstimatorOwnParams& own() const;
  EstimatorOwnParams& own();
  /// The same, as the estimator's struct `P`; throws InvalidArgument when `id`'s
  /// parameters are not a `P`.
  template <config::Visitable P>
  P& as() {
    auto* typed = dynamic_cast<OwnParamsOf<P>*>(&own());
    if (typed == nullptr)
      throw InvalidArgument("the parameters of estimator '" + id + "' are of another type");
    return typed->value;
  }
  template <config::Visitable P>
  const P& as() const {
    return const_cast<EstimatorParams*>(this)->as<P>();
  }

  /// The estimator `id` names, built with these parameters. Throws InvalidArgument when
  /// `id` is not registered.
  std::unique_ptr<Estimator> create(const EstimatorContext& context) const;

  void visit(config::Visitor& v);

 private:
  mutable std::unique_ptr<EstimatorOwnParams> own_;  ///< made on first use, for own_id_
  mutable std::string own_id_;
};

}  // namespace clb::estimation
