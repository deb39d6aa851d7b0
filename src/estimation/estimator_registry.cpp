#include "clbench/estimation/estimator_registry.hpp"

namespace clb::estimation {

EstimatorRegistry& EstimatorRegistry::instance() {
  static EstimatorRegistry registry;
  return registry;
}

void EstimatorRegistry::add(
    const std::string& id, std::string doc,
    std::function<std::unique_ptr<Estimator>(const EstimatorContext&)> factory) {
  add<NoParams>(id, std::move(doc),
                [factory = std::move(factory)](const EstimatorContext& context, const NoParams&) {
                  return factory(context);
                });
}

void EstimatorRegistry::insert(const std::string& id, Entry entry) {
  if (id.empty()) throw InvalidArgument("an estimator id must not be empty");
  if (!entries_.emplace(id, std::move(entry)).second)
    throw InvalidArgument("estimator id '" + id + "' is already registered");
}

std::vector<std::string> EstimatorRegistry::ids() const {
  std::vector<std::string> out;
  for (const auto& [id, e] : entries_) out.push_back(id);
  return out;
}

const EstimatorRegistry::Entry& EstimatorRegistry::entry(const std::string& id) const {
  const auto it = entries_.find(id);
  if (it == entries_.end()) {
    std::string known;
    for (const auto& k : ids()) known += (known.empty() ? "" : ", ") + k;
    throw InvalidArgument("unknown estimator '" + id + "'; known: " + known);
  }
  return it->second;
}

const std::string& EstimatorRegistry::doc(const std::string& id) const { return entry(id).doc; }

std::unique_ptr<EstimatorOwnParams> EstimatorRegistry::defaultParams(const std::string& id) const {
  return entry(id).make_params();
}

std::unique_ptr<Estimator> EstimatorRegistry::create(const std::string& id,
                                                     const EstimatorOwnParams& params,
                                                     const EstimatorContext& context) const {
  return entry(id).create(context, params);
}

}  // namespace clb::estimation
