// SPDX-License-Identifier: MIT
// Component registration inside a plugin.
#include "xplore/plugin.h"

#include <stdexcept>

namespace xplore {

const char* component_kind_name(ComponentKind k) {
  switch (k) {
    case ComponentKind::env: return "env";
    case ComponentKind::learner: return "learner";
    case ComponentKind::explorer: return "explorer";
  }
  return "unknown";
}

namespace {
ComponentEntry make_entry(ComponentKind kind, std::string id, std::string summary, ParamSchema schema) {
  if (id.empty()) throw std::invalid_argument("component id is empty");
  ComponentEntry e;
  e.kind = kind;
  e.id = std::move(id);
  e.summary = std::move(summary);
  e.schema = std::move(schema);
  return e;
}
}  // namespace

void ComponentRegistry::add_env(std::string id, std::string summary, ParamSchema schema, EnvFactory f) {
  auto e = make_entry(ComponentKind::env, std::move(id), std::move(summary), std::move(schema));
  e.make_env = std::move(f);
  entries_.push_back(std::move(e));
}

void ComponentRegistry::add_learner(std::string id, std::string summary, ParamSchema schema, LearnerFactory f) {
  auto e = make_entry(ComponentKind::learner, std::move(id), std::move(summary), std::move(schema));
  e.make_learner = std::move(f);
  entries_.push_back(std::move(e));
}

void ComponentRegistry::add_explorer(std::string id, std::string summary, ParamSchema schema, ExplorerFactory f) {
  auto e = make_entry(ComponentKind::explorer, std::move(id), std::move(summary), std::move(schema));
  e.make_explorer = std::move(f);
  entries_.push_back(std::move(e));
}

}  // namespace xplore
