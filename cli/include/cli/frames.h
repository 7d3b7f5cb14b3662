// Frame sequences on the command line (`voxelize --frames`, `render --frames`): the
// range of frames, and the file name of each frame. No OpenVDB types.
//
// A range is "A-B" (frames A to B), "A-B:STEP" (every STEP-th frame from A, B included
// when it is on the step), or "N" (the one frame N); frame numbers are integers from
// 0 to 999999999, and a run takes at most kMaxFrames frames.
//
// A frame's file name: the output's file name with its last run of '#' replaced by the
// frame number, zero-padded to the run's length ("out_####.vdb", frame 7:
// "out_0007.vdb"); without a '#', "_" and the number zero-padded to 4 digits go before
// the extension ("out.vdb": "out_0007.vdb"; "out": "out_0007"). Numbers wider than the
// padding keep all their digits. This is the numbering Blender's volume import reads
// as a sequence (a trailing number in the file name).
//
// A --field file named with a '#' (--field F=G_####.vdb) is each frame's own file, by
// the same rule (framedFieldOverrides).
#pragma once
#include "field/scene.h"

#include <string>
#include <vector>

namespace cli {

inline constexpr long kMaxFrames = 100000;
inline constexpr long kMaxFrameNumber = 999999999;

struct FrameRange {
  long first = 0, last = 0, step = 1;
  std::vector<long> frames() const;  // first, first + step, ... <= last
};

// Parses `text` (above) for `option`; throws std::runtime_error naming the option and
// the text: not a range, a last frame before the first, a step < 1, a number out of
// range, more than kMaxFrames frames.
FrameRange parseFrameRange(const std::string& option, const std::string& text);

// The file name of frame `frame` of the sequence `pattern` names (above).
std::string framePath(const std::string& pattern, long frame);

// Whether the file name (after the last '/') of `path` holds a '#'.
bool hasFramePattern(const std::string& path);

// `ov` with each --field file whose name holds a '#' replaced by frame `frame`'s file.
field::ParamOverrides framedFieldOverrides(const field::ParamOverrides& ov, long frame);

}  // namespace cli
