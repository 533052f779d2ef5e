#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/config.h"

namespace guidedrl {

// Name -> factory table for one interface. A factory receives the component's JSON block (whose
// "type" has been read) and the interface's build arguments; after it returns, unread keys of the
// block are rejected, so a factory only has to read what it understands.
template <class Base, class... Args>
class Registry {
 public:
  using Factory = std::function<std::unique_ptr<Base>(ConfigReader& block, Args... args)>;

  static Registry& instance() {
    static Registry registry;
    return registry;
  }

  // Returns true so that it can initialise a static (see GUIDEDRL_REGISTER).
  bool add(const std::string& name, Factory factory) {
    factories_[name] = std::move(factory);
    return true;
  }

  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const auto& entry : factories_) out.push_back(entry.first);
    return out;
  }

  std::unique_ptr<Base> build(ConfigReader& block, Args... args) const {
    const std::string type = block.string("type", std::nullopt, names());
    std::unique_ptr<Base> built = factories_.at(type)(block, std::forward<Args>(args)...);
    block.done();
    return built;
  }

 private:
  std::map<std::string, Factory> factories_;
};

#define GUIDEDRL_CONCAT_INNER(a, b) a##b
#define GUIDEDRL_CONCAT(a, b) GUIDEDRL_CONCAT_INNER(a, b)

// Registers `factory` under `name` in `RegistryType` at program start. Use once per component,
// in its .cpp file: GUIDEDRL_REGISTER(AgentRegistry, "myalgo", &MyAlgoAgent::create);
#define GUIDEDRL_REGISTER(RegistryType, name, factory)                                 \
  static const bool GUIDEDRL_CONCAT(guidedrl_registered_, __LINE__) [[maybe_unused]] = \
      ::guidedrl::RegistryType::instance().add(name, factory)

}  // namespace guidedrl
