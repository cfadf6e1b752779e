// tools/common/batch_lookup.hpp - batch tracking with the per-frame lookups on
// several threads.
//
// In batch mode with the linear scan, a frame's observe + lookup does not
// depend on any other frame's; only the chain is sequential.  batch_lookup
// runs the lookups of a block of frames on N std::threads (each with its own
// observe and lookup workspaces, allocated once), then the caller's thread
// pushes the block into the tracker in frame order (tracker::push_looked_up),
// so the result is the same as tracker::push frame by frame.  The restricted
// search needs the previous frame's hits, so it stays on tracker::push.
// Memory: per thread the two workspaces; per frame of a block one
// observed_silhouette (about 66 KB) and its hits.
#pragma once

#include "silo/library/lookup.hpp"
#include "silo/library/pose_library.hpp"

#include <algorithm>
#include <cstddef>
#include <functional>
#include <memory>
#include <thread>
#include <vector>

namespace silo::cli {

class batch_lookup {
public:
    struct frame_result {
        describe_status status = describe_status::empty;
        std::unique_ptr<observed_silhouette> obs = std::make_unique<observed_silhouette>();
        std::vector<lookup_hit> hits;
    };

    /// @param[in] threads  worker threads (>= 1; 1 runs on the caller's thread)
    /// @param[in] block    frames looked up per run() (the chain waits for a whole block)
    batch_lookup(const pose_library_view& lib, int width, int height, unsigned threads, std::size_t block, const lookup_options& lo)
        : lib_(lib), threads_(std::max(1u, threads)), lo_(lo), frames_(std::max<std::size_t>(block, 1)) {
        for (unsigned t = 0; t < threads_; ++t) {
            observe_ws_.emplace_back(observe_workspace_bytes(width, height));
            lookup_ws_.emplace_back(lookup_workspace_bytes(lib.views().size(), lo));
        }
        for (auto& f : frames_) f.hits.resize(lo.hits);
    }

    std::size_t block() const noexcept { return frames_.size(); }
    unsigned threads() const noexcept { return threads_; }

    /// Observe and look up frames first .. first + count - 1 (count <= block()); frame first + i
    /// lands in result(i).  mask_of(f) is called from the worker threads, each frame once, and must
    /// be safe to call concurrently (e.g. masks already in memory).
    void run(std::size_t first, std::size_t count, const std::function<mask_view(std::size_t)>& mask_of) {
        count = std::min(count, frames_.size());
        auto work = [&](unsigned t) {
            // Interleaved frames: neighbouring frames cost about the same, so the threads finish together.
            for (std::size_t i = t; i < count; i += threads_) {
                frame_result& r = frames_[i];
                r.hits.resize(lo_.hits);
                r.status = observe_silhouette(mask_of(first + i), observe_ws_[t], *r.obs);
                const std::size_t n = r.status == describe_status::ok ? lookup_scan(*r.obs, lib_.views(), lookup_ws_[t], r.hits, lo_) : 0;
                r.hits.resize(n);
            }
        };
        if (threads_ == 1) {
            work(0);
            return;
        }
        std::vector<std::thread> pool;
        for (unsigned t = 1; t < threads_; ++t) pool.emplace_back(work, t);
        work(0);
        for (auto& th : pool) th.join();
    }

    const frame_result& result(std::size_t i) const noexcept { return frames_[i]; }

private:
    pose_library_view lib_;
    unsigned threads_;
    lookup_options lo_;
    std::vector<frame_result> frames_;
    std::vector<std::vector<std::byte>> observe_ws_, lookup_ws_;
};

/// Track frames 0 .. n - 1 through `trk` (initialised, linear lookup) with the lookups on `bl`'s
/// threads.  on_frame(f, report) is called in frame order on the caller's thread.
template <class Tracker, class OnFrame>
void track_batch(Tracker& trk, batch_lookup& bl, std::size_t n, const std::function<mask_view(std::size_t)>& mask_of, OnFrame&& on_frame) {
    const std::size_t views = trk.library().views().size();
    for (std::size_t first = 0; first < n; first += bl.block()) {
        const std::size_t count = std::min(bl.block(), n - first);
        bl.run(first, count, mask_of);
        for (std::size_t i = 0; i < count; ++i) {
            const auto& r = bl.result(i);
            on_frame(first + i, trk.push_looked_up(r.status, *r.obs, r.hits, r.status == describe_status::ok ? std::uint32_t(views) : 0u));
        }
    }
}

} // namespace silo::cli
