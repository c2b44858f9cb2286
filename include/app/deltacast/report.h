// What rank 0 tells the user: the per-frame table on stdout, a summary, and the report file
// (JSON or CSV) with every figure of every frame.
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "deltacast/block_decomposition.h"
#include "deltacast/frame_stats.h"
#include "deltacast/mesh.h"
#include "deltacast/options.h"
#include "deltacast/value_range.h"

namespace deltacast {

// The run's mode as the table and the report name it: iso, dvr or the Sec. 5 test program.
const char* mode_name(const Options& options);

void print_run_header(std::ostream& out, const Options& options, const BlockGrid& blocks,
                      const MeshShape& mesh, RedistributionSource source, int ranks);
// "  data: DESCRIPTION, values LO to HI; iso V, transfer function over A..B": what the data's
// range made of the render settings (fit_render_settings).
void print_data_line(std::ostream& out, const Options& options, const ValueRange& data_range,
                     const RenderSettings& render);
void print_frame_row(std::ostream& out, const FrameReport& frame, bool with_header);
void print_summary(std::ostream& out, const std::vector<FrameReport>& frames,
                   RedistributionSource source);

std::string report_json(const Options& options, const std::vector<FrameReport>& frames,
                        const MeshShape& mesh);
std::string report_csv(const std::vector<FrameReport>& frames);
// Writes options.report_path in options.report_format.
void write_report(const Options& options, const std::vector<FrameReport>& frames,
                  const MeshShape& mesh);

}  // namespace deltacast
