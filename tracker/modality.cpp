#include "tracker/modality.hpp"

#include <algorithm>
#include <map>
#include <mutex>

#include "core/error.hpp"
#include "tracker/depth_modality.hpp"
#include "tracker/region_modality.hpp"
#include "tracker/silhouette_modality.hpp"

namespace lct {
namespace {

struct Registry {
  std::mutex mutex;
  std::map<std::string, ModalityFactory> factories;
  Registry() {
    factories["silhouette"] = [](const ModalityContext& c) { return std::make_unique<SilhouetteModality>(c); };
    factories["region"] = [](const ModalityContext& c) { return std::make_unique<RegionModality>(c); };
    factories["depth"] = [](const ModalityContext& c) { return std::make_unique<DepthModality>(c); };
  }
};

Registry& registry() {
  static Registry r;
  return r;
}

}  // namespace

void register_modality(const std::string& name, ModalityFactory factory) {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  r.factories[name] = std::move(factory);
}

std::vector<std::string> registered_modalities() {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  std::vector<std::string> names;
  for (const auto& [name, factory] : r.factories) names.push_back(name);
  return names;
}

std::unique_ptr<Modality> make_modality(const std::string& name, const ModalityContext& context) {
  ModalityFactory factory;
  {
    Registry& r = registry();
    std::lock_guard<std::mutex> lock(r.mutex);
    const auto it = r.factories.find(name);
    if (it != r.factories.end()) factory = it->second;
  }
  if (!factory) {
    std::string known;
    for (const std::string& n : registered_modalities()) known += (known.empty() ? "" : ", ") + n;
    throw InputError("tracker.modalities: unknown modality \"" + name + "\" (registered: " + known + ")");
  }
  return factory(context);
}

}  // namespace lct
