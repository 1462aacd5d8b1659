#include "scenario/gmr_model.hpp"

#include <stdexcept>
#include <string>

namespace pma {
namespace {

nlohmann::json row_json(const auto& row) {
  nlohmann::json j = nlohmann::json::array();
  for (Eigen::Index i = 0; i < row.size(); ++i) j.push_back(row[i]);
  return j;
}

}  // namespace

nlohmann::json gmr_model_to_json(const GmrDs& model) {
  const GaussianMixture& joint = model.mixture();
  nlohmann::json components = nlohmann::json::array();
  for (std::size_t k = 0; k < joint.weights.size(); ++k) {
    nlohmann::json covariance = nlohmann::json::array();
    for (Eigen::Index r = 0; r < joint.covariances[k].rows(); ++r)
      covariance.push_back(row_json(joint.covariances[k].row(r)));
    components.push_back({{"prior", joint.weights[k]}, {"mean", row_json(joint.means[k])}, {"covariance", covariance}});
  }
  return {{"dim", model.dim()}, {"components", std::move(components)}};
}

GmrDs gmr_model_from_config(ConfigMap& m, std::size_t d) {
  const std::int64_t dim = m.integer("dim");
  m.require(dim == static_cast<std::int64_t>(d), "dim", "the scenario's dimension " + std::to_string(d));
  const std::size_t joint = 2 * d;
  GaussianMixture mixture;
  std::vector<ConfigMap> components = m.map_list("components");
  m.require(!components.empty() && components.size() <= GmrDs::kMaxComponents, "components",
            "a list of 1 to " + std::to_string(GmrDs::kMaxComponents) + " components");
  for (ConfigMap& c : components) {
    mixture.weights.push_back(c.number("prior"));
    mixture.means.push_back(c.vector("mean", joint));
    mixture.covariances.push_back(c.matrix("covariance", joint, joint));
    c.finish();
  }
  m.finish();
  try {
    return GmrDs(mixture, d);
  } catch (const std::invalid_argument& e) {
    m.fail("components", std::string("a mixture GMR can regress on: ") + e.what());
  }
}

}  // namespace pma
