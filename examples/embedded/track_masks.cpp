// examples/embedded/track_masks.cpp - the bare-metal example: track a few frames on a
// microcontroller with silo::frame_tracker, nothing allocated, no exceptions, no RTTI.
//
// What: the library is a const array in flash (firmware_data.hpp, generated at build time by
//   silo-pack from a few bundled poses and make_firmware_data), the masks come from a const array
//   too (one bit a pixel, unpacked into one RAM mask per frame), and every pose the tracker
//   commits is printed as "frame tracked tx ty scale yaw zeta" - over semihosting on the Cortex-M
//   build (qemu-system-arm -M mps2-an500), on stdout when the same file is built for the host,
//   which is the x86 result the CI compares against.
// Memory: one static arena of frame_tracker::storage_bytes (.bss, sized at compile time from the
//   library's view count, which only sizes the lookup's heaps up to 4096 views) and one mask; the stack.
// Errors: a line "error: ..." and exit status 1.
#include "firmware_data.hpp"

#include "silo/library/pose_library.hpp"
#include "silo/library/silo_file.hpp"
#include "silo/track/frame_tracker.hpp"

#include <cstddef>
#include <cstdint>
#include <cstdio>

namespace {

constexpr int W = mask_width, H = mask_height;
using tracker_t = silo::frame_tracker<32>;

constexpr silo::frame_tracker_options options() {
    silo::frame_tracker_options o;
    o.track = silo::tracker_options{}; // first order: the second-order chain's pair states do not fit
    o.track.lookup.hits = o.track.lookup.min_hits = 8; // 16 candidates with their kinetic jumps
    o.body.calibrate = o.body.fit_frames = false;      // no body pass: its few MB are not here
    o.delay_frames = 5;
    o.max_gap_frames = 8;
    o.segment = false; // masks in, no background model
    return o;
}

alignas(64) std::byte arena[tracker_t::storage_bytes(W, H, library_views, options())];
std::uint8_t mask[W * H];
tracker_t trk;

void unpack(const unsigned char* bits) {
    for (int i = 0; i < W * H; ++i) mask[i] = (bits[i >> 3] >> (7 - (i & 7))) & 1 ? 255 : 0;
}

void print(const silo::committed_pose& p) {
    std::printf("%u %d %.3f %.3f %.3f %.4f %.3f\n", static_cast<unsigned>(p.frame), p.tracked ? 1 : 0,
                p.pose[silo::index(silo::pose_parameter::image_tx)], p.pose[silo::index(silo::pose_parameter::image_ty)],
                p.pose[silo::index(silo::pose_parameter::image_scale)], p.pose[silo::index(silo::pose_parameter::torso_yaw)],
                static_cast<double>(p.zeta));
}

} // namespace

int main() {
    silo::silo_file_view file;
    silo::pose_library_view lib;
    if (silo::silo_file_view::open(library, library_bytes, file) || silo::pose_library_view::open(file, lib)) {
        std::printf("error: the library in flash is not a valid .silo file\n");
        return 1;
    }
    if (const auto s = trk.init(lib, silo::standard_body_dimensions(), W, H, arena, options()); s != silo::frame_tracker_status::ok) {
        std::printf("error: %s\n", silo::to_string(s));
        return 1;
    }
    std::printf("silo on %s: %ux%u masks, %u library views in flash (%u bytes), tracker arena %u bytes\n",
#if defined(__arm__)
                "Cortex-M",
#else
                "the host",
#endif
                unsigned(W), unsigned(H), unsigned(lib.views().size()), unsigned(library_bytes), unsigned(sizeof arena));
    silo::committed_pose p;
    for (std::size_t f = 0; f < mask_count; ++f) {
        unpack(masks[f]);
        const auto r = trk.push_mask({mask, W, H});
        if (r.status != silo::tracker_status::ok && r.status != silo::tracker_status::skipped) {
            std::printf("error: frame %u: %s\n", unsigned(f), silo::to_string(r.status));
            return 1;
        }
        while (trk.next_pose(p)) print(p);
    }
    trk.finish();
    while (trk.next_pose(p)) print(p);
    std::printf("done: %u frames\n", unsigned(trk.emitted_frames()));
    return 0;
}
