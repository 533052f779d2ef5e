#pragma once

#include <string>

namespace guidedrl {

// Every checkpoint directory carries manifest.json, written last: the path, size and CRC-32 of
// each of its other files. A checkpoint torn by a kill or damaged on disk is then refused by name
// before anything loads it, instead of resuming into different results.
void write_checkpoint_manifest(const std::string& directory);

// Checks `directory` against its manifest: InputError naming the checkpoint, the first file that
// is missing or differs, and `remedy`. Returns false for a checkpoint from before manifests (it has
// none), which the caller accepts if it loads; it gets a manifest when it is next saved.
bool verify_checkpoint_manifest(const std::string& directory, const std::string& remedy);

}  // namespace guidedrl
