// Internal to lib/io: the results tree (one nlohmann::ordered_json, key order = file order) that
// results.yaml and results.json are both written from, so the two files cannot drift apart.
// Not for use outside lib/io (nlohmann stays a private dependency).
#pragma once

#include <nlohmann/json.hpp>

#include <string>

#include "rigcal/core/calibration_result.h"

namespace rigcal::io {

/// The full results tree of DESIGN.md "Files" plus rigcal's additions (docs/output-format.md).
nlohmann::ordered_json resultsTree(const CalibrationResult& result);

/// YAML text of a tree whose top level is an object: block maps, flow lists of numbers, matrices as
/// block lists of flow rows, lists of objects as block lists; numbers as shortest round-trip text.
std::string yamlFromTree(const nlohmann::ordered_json& tree);

/// JSON text (2-space indent, non-finite numbers as null).
std::string jsonFromTree(const nlohmann::ordered_json& tree);

}  // namespace rigcal::io
