// Every file a run will write, checked against everything it must not write over, before any work.
//
// deltacast writes only regular files that it replaces whole (output_file.h). So before a run
// starts, each output it will write (the EXR and PNG of every frame, the report, the local
// images of --dump-local) must:
//   - have a file name that is not "." or ".." and fits NAME_MAX, and, for a frame pattern, the
//     frame number only in the file name, so that one folder holds every frame;
//   - not exist, or (with --overwrite) exist as a regular file: a link, device node, FIFO, socket
//     or folder under an output's name is refused, never replaced or written through;
//   - not be one of the run's inputs (the volume file, a detached NRRD's data file, --sources,
//     --camera-path, a --tf file, a --node file), compared by device and inode;
//   - not be another output of the run, compared by normalised path (folders resolved) and, where
//     both exist, by device and inode.
// Throws UserError naming the option, the path and what would be accepted. No file is touched.
#pragma once

#include <string>
#include <vector>

#include "deltacast/options.h"

namespace deltacast {

struct NamedPath {
  std::string option;  // "--output", "--volume", ...
  std::string path;
};

// The files the run reads, with the option that names each.
std::vector<NamedPath> input_files(const Options& options);

// Rank 0's checks (the --dump-local files of every rank included).
void check_output_paths(const Options& options, int ranks);

// One line naming what a finished run wrote ("wrote out/frame.exr, out/run.json"; a frame
// pattern as its first and last file and the count), or "" when it wrote nothing.
std::string outputs_written(const Options& options);

}  // namespace deltacast
