#pragma once
// Env registry: upstream ids -> factories and option lists. Registration lives here, not in the
// env files (envpool).
#include <memory>
#include <string>
#include <vector>

#include "envs/env.h"
#include "fields/field_visitor.h"

namespace mdqn::envs {

/// Creates the env registered as `id` with upstream-named options. An unknown id throws
/// std::invalid_argument listing the known ids; bad options throw EnvOptionError.
std::unique_ptr<Env> make(const std::string& id, const EnvOptions& options = {});

/// Registered ids, sorted.
std::vector<std::string> registered_ids();

/// The ALE backend the Atari ids run on, e.g. "ALE 0.12.1 C++ library (ROMs in ...)", or why they
/// are not registered. Starts no emulator.
std::string atari_backend();

/// Walks the option list of `id` over its defaults (the docs table, `mdqn config fields env`).
/// An unknown id throws as make() does.
void visit_default_options(const std::string& id, fields::FieldVisitor& visitor);

}  // namespace mdqn::envs
