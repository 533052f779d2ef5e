#pragma once

#include <memory>
#include <string>

#include "core/config.h"
#include "core/files.h"

namespace guidedrl {

// The directory of `guidedrl run --out DIR`, and what may happen to it. guidedrl changes only a
// directory it can show it wrote: one marked as a run's, or one recognisably a run's from before
// runs were marked (the whole structure of a run, or nothing but a config.json equal to the
// config given: a point an older sweep prepared). It holds the directory's lock while it lives.
class RunDirectory {
 public:
  enum class Start {
    kFresh,     // train from the first episode: DIR holds its mark and config.json
    kResume,    // continue from DIR/checkpoints/last
    kFinished,  // DIR holds a finished run of this config: nothing to do
  };

  explicit RunDirectory(std::string path) : path_(std::move(path)) {}

  // Decides how the run starts, takes the lock, and prepares the directory; refuses (InputError,
  // nothing touched) a directory that is not this run's. `given` is the config as given (after
  // --set), `resolved` as it runs, with defaults; a saved config.json may equal either.
  //   DIR missing or empty: a fresh run.
  //   not empty, without `resume`: refused.
  //   with a checkpoint: resumed, if its config.json matches (a finished run is left alone).
  //   without one (a prepared sweep point, a run killed before its first checkpoint): started
  //   afresh over the files the run writes, if its config.json matches.
  Start open(bool resume, const Json& given, const Json& resolved);

 private:
  Start start_fresh(const Json& resolved);
  void check_resumable(const Json& given, const Json& resolved) const;
  void check_saved_config(const Json& given, const Json& resolved) const;
  void discard_partial_run() const;
  // Removes what killed writers of this run left: staging directories in DIR/checkpoints, and
  // the temporaries of the run's own files.
  void remove_leftovers() const;
  std::string file(const std::string& name) const { return path_ + "/" + name; }

  std::string path_;
  std::unique_ptr<DirectoryLock> lock_;
};

}  // namespace guidedrl
