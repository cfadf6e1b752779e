// examples/track-video: the batch pipeline in an application - a video, a folder of frames or of
// masks in, the tracked figure out as track.glb (and track.bvh, trajectory.csv), with silo-track's
// defaults.  Build: any target linking silo::pipeline.  Run:
//   track-video walk.avi out/quickstart/default.silo out/walk
#include "silo/pipeline/clip_input.hpp"
#include "silo/pipeline/clip_outputs.hpp"
#include "silo/pipeline/clip_tracker.hpp"
#include "silo/pipeline/library_file.hpp"

#include <cstdio>
#include <filesystem>

namespace sp = silo::pipeline;

static int fail(const std::string& message) {
    std::fprintf(stderr, "track-video: error: %s\n", message.c_str());
    return 1;
}

int main(int argc, char** argv) {
    if (argc != 4) return std::fprintf(stderr, "usage: track-video INPUT LIB.silo OUTDIR\n"), 2;
    sp::pipeline_error e;
    sp::library_file library; // the poses to look up, mapped in place
    if (!library.open(argv[2], e)) return fail(e.message);
    sp::clip_input input; // masks as they are; frames and video segmented (online background)
    if (!input.open(argv[1], {}, {}, e)) return fail(e.message);
    std::int64_t frames = -1; // batch keeps the whole clip: its length bounds the tracker's window
    if (!input.frames_to_come(frames, e)) return fail(e.message);
    if (frames <= 0) return fail("cannot tell how many frames the input has (a stream: use frame_tracker)");

    sp::clip_tracker tracker; // silo-track's defaults: clip_options{}
    std::string error;
    const double fps = input.fps() > 0 ? input.fps() : 30;
    if (!tracker.start(library.view(), input.width(), input.height(), std::size_t(frames), fps, {}, error)) return fail(error);
    std::vector<std::uint8_t> mask;
    silo::tracker_frame_report report;
    for (bool got = true;;) {
        if (!input.next(mask, got, e)) return fail(e.message);
        if (!got) break;
        if (!tracker.push({mask.data(), input.width(), input.height()}, input.frame().number, input.frame().name, report, error))
            return fail(error);
    }
    sp::clip_track track; // chain, body, fit, labels, smoothing
    if (!tracker.finish(track, error)) return fail(error);

    sp::clip_agreement agreement; // fitted vs observed: IoU, and which frames the edge cuts
    sp::measure_agreement(track, agreement);
    sp::world_stage_result world; // on the floor in metres, feet locked
    std::filesystem::create_directories(argv[3]);
    if (!sp::place_in_world(track, agreement, {}, world, error) || !sp::write_animation(track, world, argv[3], false, error))
        return fail(error);
    std::printf("%zu frames, mean IoU %.3f over the tracked ones: %s/track.glb\n", track.size(),
                agreement.summary.tracked.mean(), argv[3]);
    return 0;
}
