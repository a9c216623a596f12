// The stage registry (rubblequake/pipeline/stages.h).
#include "rubblequake/pipeline/stages.h"

#include <algorithm>
#include <stdexcept>

#include "run_context.h"
#include "rubblequake/core/errors.h"

namespace rubblequake::pipeline {
namespace {

std::vector<StageDefinition>& registry() {
  // The built-in stages (docs/pipeline.md; pipeline/src/stage_NAME.cpp), listed here rather than
  // registered from their own files: a static library drops unreferenced self-registering
  // objects.  Added stages join them.
  static std::vector<StageDefinition> r = {
      {10, "frequency", [](StageContext& c) { return frequency_stage(*c.run); }, true},
      {20, "loading", [](StageContext& c) { return loading_stage(*c.run); }, true},
      {30, "history", [](StageContext& c) { return history_stage(*c.run); }, true},
      {40, "bed", [](StageContext& c) { return bed_stage(*c.run); }, true},
      {50, "shake", [](StageContext& c) { return shake_stage(*c.run); }, true},
      {60, "outputs", {}, true},
  };
  return r;
}

}  // namespace

void StageContext::missing_product(const std::string& name, const char* why) {
  throw RunError("stage product '" + name + "' is " + why + " (a stage reads only what a stage before it made)");
}

bool register_stage(StageDefinition d) {
  auto& r = registry();
  if (!d.make) throw std::invalid_argument("register_stage '" + d.name + "': no make function");
  if (d.name.empty()) throw std::invalid_argument("register_stage: an empty name");
  if (d.builtin) throw std::invalid_argument("register_stage '" + d.name + "': builtin is for the six stages of docs/pipeline.md");
  if (d.order >= 60)
    throw std::invalid_argument("register_stage '" + d.name + "': order " + std::to_string(d.order) +
                                " is not below 60 (outputs, the last stage)");
  for (const auto& e : r) {
    if (e.name == d.name) throw std::invalid_argument("register_stage: the stage '" + d.name + "' is registered already");
    if (e.order == d.order)
      throw std::invalid_argument("register_stage '" + d.name + "': order " + std::to_string(d.order) + " is '" + e.name + "''s");
  }
  r.push_back(std::move(d));
  return true;
}

std::vector<StageDefinition> registered_stages() {
  std::vector<StageDefinition> r = registry();
  std::stable_sort(r.begin(), r.end(), [](const StageDefinition& a, const StageDefinition& b) { return a.order < b.order; });
  return r;
}

}  // namespace rubblequake::pipeline
