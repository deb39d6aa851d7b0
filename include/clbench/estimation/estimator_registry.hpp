#pragma once
/// \file Estimators by id: each registry entry is a factory plus the estimator's own
/// parameter struct.
///
/// An estimator's parameters are a Visitable struct like every other part's. In an
/// experiment they sit under `estimator`, beside `id` and the start phase:
///
/// \code{.yaml}
///   estimator: {id: msckf, start_duration_s: 10, max_clones: 12, klt: {max_features: 150}}
/// \endcode
///
/// Loading reads the chosen estimator's fields only (another estimator's field is an
/// unknown key), the resolved config.yaml holds only them, and the schema lists each
/// estimator's fields under its id. Each built-in estimator registers itself from its own
/// source file with an `EstimatorRegistration`; a program that links libclbench adds its
/// own with `EstimatorRegistry::add` before loading an experiment that names it
/// (docs/examples/custom_estimator).
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "clbench/config/visitor.hpp"
#include "clbench/core/error.hpp"
#include "clbench/estimation/estimator.hpp"

namespace clb::estimation {

/// The parameters of one estimator, whatever their struct: what `EstimatorParams` holds.
class EstimatorOwnParams {
 public:
  virtual ~EstimatorOwnParams() = default;
  virtual void visit(config::Visitor& v) = 0;
  virtual std::unique_ptr<EstimatorOwnParams> clone() const = 0;
};

/// The parameters of an estimator whose struct is `P`.
template <config::Visitable P>
class OwnParamsOf final : public EstimatorOwnParams {
 public:
  P value{};
  void visit(config::Visitor& v) override { value.visit(v); }
  std::unique_ptr<EstimatorOwnParams> clone() const override {
    return std::make_unique<OwnParamsOf>(*this);
  }
};

/// The parameter struct of an estimator that has none.
struct NoParams {
  void visit(config::Visitor&) {}
};

template <class P>
using EstimatorFactoryOf =
    std::function<std::unique_ptr<Estimator>(const EstimatorContext&, const P&)>;

class EstimatorRegistry {
 public:
  static EstimatorRegistry& instance();

  /// Registers `id` with parameter struct `P` (its defaults are the estimator's defaults)
  /// and a one-line `doc` for the schema. Throws InvalidArgument when `id` is taken.
  template <config::Visitable P>
  void add(const std::string& id, std::string doc, EstimatorFactoryOf<P> factory) {
    Entry entry;
    entry.doc = std::move(doc);
    entry.make_params = [] { return std::make_unique<OwnParamsOf<P>>(); };
    entry.create = [id, factory = std::move(factory)](const EstimatorContext& context,
                                                      const EstimatorOwnParams& params) {
      const auto* own = dynamic_cast<const OwnParamsOf<P>*>(&params);
      if (own == nullptr)
        throw InvalidArgument("estimator '" + id + "' given another estimator's parameters");
      return factory(context, own->value);
    };
    insert(id, std::move(entry));
  }
  /// Registers `id`, an estimator without parameters.
  void add(const std::string& id, std::string doc,
           std::function<std::unique_ptr<Estimator>(const EstimatorContext&)> factory);

  bool contains(const std::string& id) const { return entries_.count(id) > 0; }
  std::vector<std::string> ids() const;
  /// Throws InvalidArgument naming the known ids when `id` is unknown (also below).
  const std::string& doc(const std::string& id) const;
  /// The default parameters of `id`.
  std::unique_ptr<EstimatorOwnParams> defaultParams(const std::string& id) const;
  /// Builds `id` with `params` (made by defaultParams(id), then loaded).
  std::unique_ptr<Estimator> create(const std::string& id, const EstimatorOwnParams& params,
                                    const EstimatorContext& context) const;

 private:
  struct Entry {
    std::string doc;
    std::function<std::unique_ptr<EstimatorOwnParams>()> make_params;
    std::function<std::unique_ptr<Estimator>(const EstimatorContext&, const EstimatorOwnParams&)>
        create;
  };
  EstimatorRegistry() = default;
  void insert(const std::string& id, Entry entry);
  const Entry& entry(const std::string& id) const;
  std::map<std::string, Entry> entries_;
};

/// Registers an estimator when libclbench (or the program) is loaded; the built-in ones
/// each have one in their own source file:
/// \code
///   const EstimatorRegistration kMsckf("msckf", "doc", makeMsckfEstimator);
/// \endcode
struct EstimatorRegistration {
  template <config::Visitable P>
  EstimatorRegistration(const std::string& id, std::string doc,
                        std::unique_ptr<Estimator> (*factory)(const EstimatorContext&, const P&)) {
    EstimatorRegistry::instance().add<P>(id, std::move(doc), factory);
  }
  EstimatorRegistration(const std::string& id, std::string doc,
                        std::unique_ptr<Estimator> (*factory)(const EstimatorContext&)) {
    EstimatorRegistry::instance().add(id, std::move(doc), factory);
  }
};

}  // namespace clb::estimation
