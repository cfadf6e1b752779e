// silo/io/label_changes.hpp - left/right label consistency of a tracked clip
// against its truth: how often the legs and the arms change sides.
//
// What: per frame, which labelling of a limb group (legs: ankles, knees, toes;
//   arms: wrists, elbows, hands) is closer to the truth in the image (x, y):
//   "same" (l_ on l_) or "swapped" (l_ on r_), by the summed point distances.
//   A frame where the two sums differ by less than `undecided_px` per point is
//   undecided and keeps the previous frame's label (legs crossing in a side
//   view look alike either way).  Reported: the number of label changes through
//   the clip and the share of decided frames off the clip's majority labelling.
//   A clip with no change has one consistent 3-D labelling (a whole-clip mirror
//   is what --mirror forgives).  The definition is ../shared/tools/swaps.py's,
//   operation for operation (tested against it).
// WHY a separate figure: a swap inside the clip costs a few pixels of RMS but
//   is a limb teleporting across the body in the exported animation.
// Frames are taken in index order, those in both files; points by name.
// Memory: allocates (formats code).  Errors: false and a message (no common
//   frame, a limb point missing from either file).
#pragma once

#include "silo/io/points_json.hpp"

#include <cstddef>
#include <string>

namespace silo::io {

struct limb_label_figures {
    std::size_t changes = 0;       ///< label changes through the clip (undecided frames carry the last label)
    std::size_t decided = 0;       ///< frames with a label (the first decided one and every one after it)
    std::size_t off_majority = 0;  ///< decided frames whose label is not the clip's majority
    bool majority_swapped = false; ///< the majority labelling is "swapped" (ties: "same")
    double off_majority_share() const { return decided ? double(off_majority) / double(decided) : 0.0; }
};

struct label_change_result {
    std::size_t frames = 0; ///< frames in both files
    limb_label_figures legs, arms;
};

struct label_change_options {
    double undecided_px = 3.0; ///< per point: closer than this either way = undecided (swaps.py's 3 px)
};

/// Count the label changes of legs and arms of `tracked` against `truth`.
bool count_label_changes(const points_file& tracked, const points_file& truth, const label_change_options& options,
                         label_change_result& out, std::string& error);

} // namespace silo::io
