#pragma once

#include <map>
#include <string>

namespace guidedrl {

// The JSON text of each built-in structure by name, compiled from core/structures/*.json (the
// generated builtin_structure_files.cpp), so that a run reads no data file of the installation.
const std::map<std::string, const char*>& builtin_structure_files();

}  // namespace guidedrl
