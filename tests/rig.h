// A registry rig with the built-ins and mock behaviours, shared by the tests.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "epuck_ring.h"
#include "vehicles/builtins.h"
#include "vehicles/core/controller.h"
#include "vehicles/testing.h"

namespace vehicles::testsupport {

// A registry with the built-ins and the mock type, logging into a fresh call log.
struct Rig {
  std::shared_ptr<testing::CallLog> log = std::make_shared<testing::CallLog>();
  Registry registry;
  Rig() {
    registerBuiltins(registry);
    testing::registerMock(registry, log);
  }
  Controller build(const Json& config) const { return Controller::fromJson(config, registry); }
  Controller build(const char* text) const { return build(Json::parse(text)); }
  int calls(const std::string& name) const {
    auto it = log->find(name);
    return it == log->end() ? 0 : it->second;
  }
};

}  // namespace vehicles::testsupport
