// Left/right label changes of legs and arms (label_changes.hpp): ../shared/tools/swaps.py's definition.
#include "silo/io/label_changes.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace silo::io {
namespace {

std::ptrdiff_t find_name(const std::vector<std::string>& names, const std::string& n) {
    const auto it = std::find(names.begin(), names.end(), n);
    return it == names.end() ? -1 : it - names.begin();
}

// Indices of l_/r_ PART in both files: {tracked l, tracked r, truth l, truth r}.
bool limb_indices(const points_file& tracked, const points_file& truth, const char* part, std::array<std::ptrdiff_t, 4>& ix,
                  std::string& error) {
    const std::string l = std::string("l_") + part, r = std::string("r_") + part;
    ix = {find_name(tracked.names, l), find_name(tracked.names, r), find_name(truth.names, l), find_name(truth.names, r)};
    for (std::size_t k = 0; k < 4; ++k)
        if (ix[k] < 0) {
            error = std::string(k < 2 ? "the tracked file" : "the truth") + " has no point " + (k % 2 ? r : l);
            return false;
        }
    return true;
}

double distance(const std::array<double, 3>& a, const std::array<double, 3>& b) { return std::hypot(a[0] - b[0], a[1] - b[1]); }

} // namespace

bool count_label_changes(const points_file& tracked, const points_file& truth, const label_change_options& options,
                         label_change_result& out, std::string& error) {
    out = {};
    struct group {
        std::array<const char*, 3> parts;
        limb_label_figures* figures;
    };
    const group groups[] = {{{"ankle", "knee", "toe"}, &out.legs}, {{"wrist", "elbow", "hand"}, &out.arms}};
    // Frames in both files, in index order (std::map is ordered).
    std::vector<std::pair<const std::vector<std::array<double, 3>>*, const std::vector<std::array<double, 3>>*>> frames;
    for (const auto& [index, pts] : truth.frames) {
        const auto it = tracked.frames.find(index);
        if (it != tracked.frames.end()) frames.emplace_back(&it->second, &pts);
    }
    if (frames.empty()) {
        error = "no frame index is in both files";
        return false;
    }
    out.frames = frames.size();
    for (const group& g : groups) {
        std::array<std::array<std::ptrdiff_t, 4>, 3> ix{};
        for (std::size_t p = 0; p < 3; ++p)
            if (!limb_indices(tracked, truth, g.parts[p], ix[p], error)) return false;
        // -1 no label yet, 0 same, 1 swapped.
        std::vector<int> labels;
        int last = -1;
        for (const auto& [o, t] : frames) {
            double same = 0, swap = 0;
            for (const auto& k : ix) {
                const std::size_t ol = std::size_t(k[0]), orr = std::size_t(k[1]), tl = std::size_t(k[2]), tr = std::size_t(k[3]);
                if (std::max({ol, orr}) >= o->size() || std::max({tl, tr}) >= t->size()) {
                    error = "a frame has fewer points than its names";
                    return false;
                }
                same += distance((*o)[ol], (*t)[tl]) + distance((*o)[orr], (*t)[tr]);
                swap += distance((*o)[ol], (*t)[tr]) + distance((*o)[orr], (*t)[tl]);
            }
            const int lab = std::abs(same - swap) / double(2 * ix.size()) < options.undecided_px ? last : (same < swap ? 0 : 1);
            if (lab >= 0) labels.push_back(lab);
            last = lab;
        }
        limb_label_figures& f = *g.figures;
        f.decided = labels.size();
        for (std::size_t i = 1; i < labels.size(); ++i) f.changes += labels[i] != labels[i - 1];
        const auto swapped = std::size_t(std::count(labels.begin(), labels.end(), 1));
        f.majority_swapped = swapped > labels.size() - swapped;
        f.off_majority = f.majority_swapped ? labels.size() - swapped : swapped;
    }
    return true;
}

} // namespace silo::io
