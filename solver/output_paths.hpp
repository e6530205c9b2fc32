#pragma once
// Outputs checked before any work starts, so a command never overwrites one of its inputs, never writes
// two of its outputs to one file, and never finds out after an hour of settling that it cannot write
// its summary.
//
// Rationale.
// - Identity, not spelling: "scan.stl", "./scan.stl" and a hard or symbolic link to it are one file. An
//   existing output is compared with the inputs by device and inode (std::filesystem::equivalent); one
//   that does not exist yet cannot be an existing input, but two outputs that do not exist yet are
//   compared by their absolute, lexically normal paths (with the folder's own links resolved).
// - Writable up front: the output's folder must exist, be a folder and accept a new file. That is tested
//   by creating and removing a probe file there (access(2) is wrong under root and on read-only mounts),
//   so a run that would fail at its last write fails at its first line instead.
// - Each path carries the option or argument that named it ("--json", "SCAN"), so the message tells the
//   user which word on their command line to change.
#include <filesystem>
#include <string>
#include <vector>

namespace plantdem {

/// A path named on a command line, with the option or argument that named it.
struct NamedPath {
  std::string option;           ///< "--json", "-o", "SCAN", "--measured"
  std::filesystem::path path;   ///< as given (empty: not given, skipped)
};

/// Throws InputError (naming the option and the path) when an output is one of the inputs, when two
/// outputs are one file, when an output names an existing folder, or when an output's folder is missing,
/// not a folder or not writable. `dir_outputs` are run folders (`-o RUN_DIR`): they may exist, must
/// not be an input file, and the nearest folder on their path that exists must be writable (the run
/// folder is made with its missing parents). Nothing is created or left behind.
void check_outputs(const std::vector<NamedPath>& inputs, const std::vector<NamedPath>& file_outputs,
                   const std::vector<NamedPath>& dir_outputs = {});

/// Throws InputError when one of `files` is one of the inputs (by identity, as check_outputs compares):
/// the files a run folder will hold, which check_outputs does not probe one by one because the folder
/// may not exist yet.
void check_not_inputs(const std::vector<NamedPath>& inputs, const std::vector<NamedPath>& files);

/// The files `names` a folder output will hold, each named "OPTION (NAME in it)", for check_not_inputs.
std::vector<NamedPath> files_in(const NamedPath& folder, const std::vector<std::string>& names);

/// Throws InputError when an input is the folder `replaced` or lies inside it: a folder that is written
/// anew as a whole (an HTML report) would take those inputs with it.
void check_inputs_outside(const std::vector<NamedPath>& inputs, const NamedPath& replaced);

/// True when `p` exists. Otherwise false, with `why` the file system's reason when it gave one (a name
/// too long for it, a folder on the way that cannot be read) and empty when the file is simply not there:
/// a bad path becomes the caller's InputError, never a library exception.
bool exists_or_why(const std::filesystem::path& p, std::string& why);

/// Removes temporaries that an earlier, killed write of `target` left beside it
/// (".NAME.tmp.PID.N" whose process no longer runs, and the older ".NAME.tmpN" form). Returns how many.
int remove_stale_temporaries(const std::filesystem::path& target);

}  // namespace plantdem
