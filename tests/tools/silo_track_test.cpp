// silo-track and silo-eval, run as a user runs them: a real held-out walk rendered by silo-render,
// a small library built by silo-pack, every output checked by an independent reader.
#include "io/gltf_validation.hpp"
#include "segment/synthetic.hpp"
#include "support.hpp"

#include "silo/io/frame_source.hpp"
#include "silo/io/image_io.hpp"
#include "silo/io/mocap_file.hpp"
#include "silo/io/motion.hpp"
#include "silo/io/overlay.hpp"
#include "silo/io/points_json.hpp"
#include "silo/io/track_export.hpp"
#include "silo/body/points_of_interest.hpp"
#include "silo/body/pose_parameters.hpp"

#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <vector>
#include <filesystem>
#include <string>

namespace fs = std::filesystem;

namespace {

std::string tool(const char* name) { return "'" + (silo::test::tools_dir() / name).string() + "' "; }
std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

void write_text(const fs::path& p, const std::string& s) {
    std::FILE* f = std::fopen(p.string().c_str(), "wb");
    REQUIRE(f);
    std::fwrite(s.data(), 1, s.size(), f);
    std::fclose(f);
}

nlohmann::json report_of(const fs::path& out) { return nlohmann::json::parse(silo::test::read_text(out / "report.json")); }

// A small library (two walks, 12 azimuths) and 30 rendered frames of the held-out walk 16_15.
void make_library_and_walk(const fs::path& lib, const fs::path& masks) {
    const fs::path src = silo::test::source_dir();
    auto r = silo::test::run_command(tool("silo-pack") + q(src / "data/mocap/asf-amc/02/02_01.amc") + " " +
                                     q(src / "data/mocap/asf-amc/05/05_01.amc") + " --azimuths 12 --quiet -o " + q(lib));
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    r = silo::test::run_command(tool("silo-render") + q(src / "data/eval/mocap/asf-amc/16/16_15.amc") +
                                " --frames 30 --azimuth 90 --size 480x240 --quiet -o " + q(masks));
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
}

// The rendered masks as a person (flat colour) over a textured, noisy scene: clip.y4m, frames/ (PNG),
// and plate.y4m (the empty scene, 5 frames).
void make_video(const fs::path& masks, const fs::path& dir) {
    const int w = 480, h = 240;
    silo::test::synthetic_scene scene(w, h, 5);
    std::vector<std::vector<silo::rgb8>> frames, plate;
    fs::create_directories(dir / "frames");
    for (int i = 0; i < 30; ++i) {
        char name[32];
        std::snprintf(name, sizeof name, "mask_%05d.png", i);
        silo::io::image8 m;
        silo::io::image_read_options ro;
        ro.channels = 1;
        REQUIRE(silo::io::read_image((masks / name).string(), m, ro));
        frames.push_back(scene.frame_with_mask(m.pixels));
        std::string png;
        REQUIRE(silo::io::encode_png(reinterpret_cast<const std::uint8_t*>(frames.back().data()), w, h, 3, w * 3, png));
        std::snprintf(name, sizeof name, "in%06d.png", i + 1);
        write_text(dir / "frames" / name, png);
    }
    for (int i = 0; i < 5; ++i) plate.push_back(scene.frame_with_mask({}));
    write_text(dir / "clip.y4m", silo::test::y4m_c444(w, h, frames));
    write_text(dir / "plate.y4m", silo::test::y4m_c444(w, h, plate));
}

} // namespace

TEST_CASE("silo-track: masks of a held-out walk -> poses, points, report, glTF, BVH, overlays; silo-eval scores them") {
    const fs::path dir = silo::test::fresh_temp_dir("silo-track-walk");
    const fs::path src = silo::test::source_dir();
    const fs::path lib = dir / "walk.silo", masks = dir / "masks", out = dir / "track";
    // Library: the two walks 02_01 and 05_01, 12 azimuths (fast to build).
    auto r = silo::test::run_command(tool("silo-pack") + q(src / "data/mocap/asf-amc/02/02_01.amc") + " " +
                                     q(src / "data/mocap/asf-amc/05/05_01.amc") + " --azimuths 12 --quiet -o " + q(lib));
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    r = silo::test::run_command(tool("silo-render") + q(src / "data/eval/mocap/asf-amc/16/16_15.amc") +
                                " --frames 30 --azimuth 90 --size 480x240 --quiet -o " + q(masks));
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    r = silo::test::run_command(tool("silo-track") + q(masks) + " -l " + q(lib) + " -o " + q(out) + " --quiet --gltf");
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    for (const char* f : {"poses.csv", "points20.json", "report.json", "track.glb", "track.gltf", "track.bin", "track.bvh",
                          "overlays.png", "energy.svg", "overlays/overlay_00029.png"})
        CHECK_MESSAGE(fs::exists(out / f), f);

    // report.json: one entry per frame, and the fitted silhouettes overlap the observed ones.
    const nlohmann::json rep = nlohmann::json::parse(silo::test::read_text(out / "report.json"));
    REQUIRE(rep["per_frame"].size() == 30);
    CHECK(rep["input_kind"] == "masks"); // a folder of strictly 0/255 images
    CHECK(rep["skipped_frames"] == 0);
    CHECK(rep["mean_iou"].get<double>() > 0.6);

    // poses.csv re-read by the project's reader, BVH re-read: 30 frames each.
    std::vector<silo::pose_vector> poses;
    std::vector<std::size_t> numbers;
    REQUIRE(silo::io::read_poses_csv_file((out / "poses.csv").string(), poses, numbers));
    CHECK(poses.size() == 30);
    silo::io::motion m;
    REQUIRE(silo::io::read_mocap_file((out / "track.bvh").string(), m, {}));
    CHECK(m.frame_count == 30);

    // The glTF parses and, where the Khronos validator is installed, has no errors or warnings.
    tinygltf::Model model;
    CHECK(silo::test::load_gltf(out / "track.glb", model));
    silo::test::run_gltf_validator(out / "track.glb");

    // silo-eval: the paper's metric; loose bounds (a 2-walk, 12-view library), the figures of
    // record are in docs/tracking-synthetic.md.
    r = silo::test::run_command(tool("silo-eval") + q(out / "points20.json") + " " + q(masks / "truth.json") + " --json");
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    const nlohmann::json ev = nlohmann::json::parse(r.output);
    CHECK(ev["frames"] == 30);
    CHECK(ev["overall"]["horizontal"].get<double>() < 15.0);
    CHECK(ev["overall"]["vertical"].get<double>() < 8.0);
    // Scoring the truth against itself gives zero.
    r = silo::test::run_command(tool("silo-eval") + q(masks / "truth.json") + " " + q(masks / "truth.json") + " --json");
    REQUIRE(r.exit_code == 0);
    CHECK(nlohmann::json::parse(r.output)["overall"]["horizontal"].get<double>() == doctest::Approx(0.0));
}

TEST_CASE("silo-track: bad input gives a message and a non-zero exit") {
    const fs::path dir = silo::test::fresh_temp_dir("silo-track-bad");
    fs::create_directories(dir / "empty");
    auto r = silo::test::run_command(tool("silo-track") + q(dir / "empty") + " -l " + q(dir / "none.silo") + " -o " + q(dir / "o"));
    CHECK(r.exit_code != 0);
    CHECK(r.output.find("none.silo") != std::string::npos);
    r = silo::test::run_command(tool("silo-track") + q(dir / "empty"));
    CHECK(r.exit_code != 0);
    r = silo::test::run_command(tool("silo-eval") + q(dir / "missing.json") + " " + q(dir / "missing.json"));
    CHECK(r.exit_code != 0);
    CHECK(r.output.find("missing.json") != std::string::npos);
    CHECK(!fs::exists(dir / "o"));
}

TEST_CASE("silo-track: a video is segmented then tracked; frames folders too; overlays over the real (colour) frames") {
    const fs::path dir = silo::test::fresh_temp_dir("silo-track-video");
    const fs::path lib = dir / "walk.silo", masks = dir / "masks";
    make_library_and_walk(lib, masks);
    make_video(masks, dir);
    const std::string common = " -l " + q(lib) + " --quiet --background plate:" + q(dir / "plate.y4m");
    auto r = silo::test::run_command(tool("silo-track") + q(dir / "clip.y4m") + common + " --save-masks --save-fitted -o " + q(dir / "v"));
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    nlohmann::json rep = report_of(dir / "v");
    CHECK(rep["input_kind"] == "video");
    CHECK(rep["background"] == "plate");
    CHECK(rep["overlay_on"] == "frame");
    CHECK(rep["per_frame"].size() == 30);
    CHECK(rep["per_frame"][0]["number"] == 1); // y4m frames are numbered from 1
    CHECK(rep["mean_iou"].get<double>() > 0.6);
    CHECK(fs::exists(dir / "v" / "masks" / "mask_000030.png"));
    CHECK(fs::exists(dir / "v" / "fitted" / "fitted_000030.png"));
    // The overlay is drawn over the colour frame, not over the mask.
    silo::io::image8 ov;
    REQUIRE(silo::io::read_image((dir / "v" / "overlays" / "overlay_00000.png").string(), ov));
    std::size_t coloured = 0;
    for (std::size_t i = 0; i + 2 < ov.pixels.size(); i += 3) coloured += ov.pixels[i] != ov.pixels[i + 2];
    CHECK(coloured > ov.pixels.size() / 6);
    // The same frames as PNGs: a folder of photographs, not masks, so it is segmented; same result.
    r = silo::test::run_command(tool("silo-track") + q(dir / "frames") + common + " -o " + q(dir / "f"));
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    rep = report_of(dir / "f");
    CHECK(rep["input_kind"] == "frames");
    CHECK(rep["per_frame"][0]["number"] == 1);
    CHECK(rep["mean_iou"].get<double>() > 0.6);
    // --masks on the same folder would threshold the photographs: the option is obeyed.
    r = silo::test::run_command(tool("silo-track") + q(dir / "frames") + " -l " + q(lib) + " --quiet --masks --no-overlays -o " +
                                q(dir / "m"));
    if (r.exit_code == 0) CHECK(report_of(dir / "m")["input_kind"] == "masks");
    // Video through ffmpeg (length unknown until counted), with --start.
    if (silo::io::find_executable("ffmpeg")) {
        const std::string enc = "ffmpeg -hide_banner -loglevel error -nostdin -y -i " + q(dir / "clip.y4m") + " -c:v ffv1 " +
                                q(dir / "clip.mkv");
        REQUIRE(std::system(enc.c_str()) == 0);
        r = silo::test::run_command(tool("silo-track") + q(dir / "clip.mkv") + common + " --start 5 --no-overlays -o " + q(dir / "mkv"));
        REQUIRE_MESSAGE(r.exit_code == 0, r.output);
        rep = report_of(dir / "mkv");
        CHECK(rep["input_kind"] == "video");
        CHECK(rep["per_frame"].size() == 25);
        CHECK(rep["per_frame"][0]["number"] == 6);
    } else {
        MESSAGE("ffmpeg not installed: skipping the video-file case");
    }
    fs::remove_all(dir);
}

TEST_CASE("examples/track-video: the batch pipeline as a library object writes silo-track's track.glb, track.bvh and trajectory.csv") {
    // The example (under 60 lines) runs silo::pipeline with its defaults; silo-track with its own
    // defaults must give the same bytes, on masks and on a folder of colour frames (segmented,
    // online background: the example has no options).
    const fs::path dir = silo::test::fresh_temp_dir("silo-track-example");
    const fs::path lib = dir / "walk.silo", masks = dir / "masks";
    make_library_and_walk(lib, masks);
    make_video(masks, dir);
    for (const char* in : {"masks", "frames"}) {
        CAPTURE(in);
        const fs::path a = dir / (std::string(in) + "-example"), b = dir / (std::string(in) + "-track");
        auto r = silo::test::run_command(tool("track-video") + q(dir / in) + " " + q(lib) + " " + q(a));
        REQUIRE_MESSAGE(r.exit_code == 0, r.output);
        CHECK(r.output.find("30 frames, mean IoU") != std::string::npos);
        r = silo::test::run_command(tool("silo-track") + q(dir / in) + " -l " + q(lib) + " --quiet --no-overlays -o " + q(b));
        REQUIRE_MESSAGE(r.exit_code == 0, r.output);
        for (const char* f : {"track.glb", "track.bvh", "trajectory.csv"}) {
            CAPTURE(f);
            const std::string x = silo::test::read_text(a / f), y = silo::test::read_text(b / f);
            CHECK(!x.empty());
            CHECK(x == y);
        }
    }
    // Its errors name what is wrong and exit non-zero.
    auto r = silo::test::run_command(tool("track-video") + q(dir / "none") + " " + q(lib) + " " + q(dir / "x"));
    CHECK(r.exit_code == 1);
    CHECK(r.output.find("track-video: error:") != std::string::npos);
    r = silo::test::run_command(tool("track-video"));
    CHECK(r.exit_code == 2);
}

TEST_CASE("silo-track --online: y4m on stdin, lines printed as committed equal the final poses.csv; a long delay is batch") {
    const fs::path dir = silo::test::fresh_temp_dir("silo-track-online");
    const fs::path lib = dir / "walk.silo", masks = dir / "masks";
    make_library_and_walk(lib, masks);
    make_video(masks, dir);
    const std::string common = " -l " + q(lib) + " --quiet --background plate:" + q(dir / "plate.y4m");
    // Batch, for reference.
    auto r = silo::test::run_command(tool("silo-track") + q(dir / "clip.y4m") + common + " -o " + q(dir / "batch"));
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    // Online from stdin, delay 0.2 s = 5 frames at the y4m's 25 frames/s: the printed lines are final.
    // The body is calibrated on the first 12 committed frames (the shortest window), the lines held till then.
    r = silo::test::run_command("cat " + q(dir / "clip.y4m") + " | " + tool("silo-track") + " -" + common +
                                " --online --delay 0.2 --calibration-seconds 0.4 -o " + q(dir / "online") + " --online-out " +
                                q(dir / "lines.csv"));
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    const nlohmann::json rep = report_of(dir / "online");
    CHECK(rep["settings"]["online"] == true);
    CHECK(rep["settings"]["delay_frames"] == 5);
    CHECK(rep["overlay_on"] == "mask"); // stdin cannot be read twice
    CHECK(rep["settings"]["lines_printed_while_streaming"].get<int>() > 0);
    CHECK(rep.contains("fit"));
    CHECK(rep["fit"]["calibrated"] == true);
    CHECK(silo::test::read_text(dir / "lines.csv") == silo::test::read_text(dir / "online" / "poses.csv"));
    // The chain alone (no body pass), for the properties below: without smoothing the lines are the
    // committed chain's poses, printed at the delay; a delay longer than the clip is the batch result.
    const std::string chain = " --no-calibrate --no-fit";
    r = silo::test::run_command(tool("silo-track") + q(dir / "clip.y4m") + common + chain + " -o " + q(dir / "batch_chain"));
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    r = silo::test::run_command(tool("silo-track") + q(dir / "clip.y4m") + common + chain + " --online --delay 0.2 --no-smooth -o " +
                                q(dir / "raw") + " > " + q(dir / "raw.csv"));
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    CHECK(silo::test::read_text(dir / "raw.csv") == silo::test::read_text(dir / "raw" / "poses.csv"));
    // (each line waits the delay, then the label lag: limb_labels.hpp)
    const nlohmann::json raw_rep = report_of(dir / "raw");
    CHECK(raw_rep["labels"]["lag_frames"].get<int>() == 8);
    CHECK(raw_rep["labels"]["strides"] == true);
    CHECK(raw_rep["settings"]["lines_printed_while_streaming"].get<int>() >= 30 - 5 - 8 - 1);
    // A delay longer than the clip commits nothing until the end: exactly the batch result.
    r = silo::test::run_command(tool("silo-track") + q(dir / "clip.y4m") + common + chain + " --first-order --online --delay 10 -o " +
                                q(dir / "long") + " > /dev/null");
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    CHECK(silo::test::read_text(dir / "long" / "poses.csv") == silo::test::read_text(dir / "batch_chain" / "poses.csv"));
    // The second-order chain online: the same two properties.
    const std::string second = chain + " --second-order --hits 20";
    r = silo::test::run_command(tool("silo-track") + q(dir / "clip.y4m") + common + second + " -o " + q(dir / "batch2"));
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    r = silo::test::run_command(tool("silo-track") + q(dir / "clip.y4m") + common + second + " --online --delay 0.2 -o " +
                                q(dir / "online2") + " > " + q(dir / "lines2.csv"));
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    CHECK(silo::test::read_text(dir / "lines2.csv") == silo::test::read_text(dir / "online2" / "poses.csv"));
    r = silo::test::run_command(tool("silo-track") + q(dir / "clip.y4m") + common + second + " --online --delay 10 -o " +
                                q(dir / "long2") + " > /dev/null");
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    CHECK(silo::test::read_text(dir / "long2" / "poses.csv") == silo::test::read_text(dir / "batch2" / "poses.csv"));
    // --online refuses what it cannot do.
    r = silo::test::run_command(tool("silo-track") + q(dir / "clip.y4m") + common + " --online --oracle " + q(masks / "truth.json") +
                                " -o " + q(dir / "x"));
    CHECK(r.exit_code == 2);
    CHECK(r.output.find("--oracle needs the whole clip") != std::string::npos);
    fs::remove_all(dir);
}

TEST_CASE("silo-track: a file that is not video, an empty y4m and frames over 16 Mpixel are named in the message") {
    const fs::path dir = silo::test::fresh_temp_dir("silo-track-badvideo");
    const fs::path lib = dir / "walk.silo";
    auto r = silo::test::run_command(tool("silo-pack") + q(silo::test::source_dir() / "data/mocap/asf-amc/02/02_01.amc") +
                                     " --azimuths 4 --quiet -o " + q(lib));
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    write_text(dir / "notes.txt", "this is not a video\n");
    write_text(dir / "empty.y4m", "YUV4MPEG2 W64 H48 F25:1 C444\n");
    for (const char* name : {"notes.txt", "empty.y4m"}) {
        CAPTURE(name);
        r = silo::test::run_command(tool("silo-track") + q(dir / name) + " -l " + q(lib) + " -o " + q(dir / "o"));
        CHECK(r.exit_code != 0);
        CHECK(r.output.find(name) != std::string::npos);
        r = silo::test::run_command(tool("silo-track") + " - --online -l " + q(lib) + " -o " + q(dir / "o") + " < " + q(dir / name));
        CHECK(r.exit_code != 0);
        CHECK(r.output.find("stdin") != std::string::npos);
    }
    // Frames over 16 Mpixel are refused before anything is allocated for them, as silo-segment does.
    write_text(dir / "huge.y4m", "YUV4MPEG2 W5000 H4000 F25:1 C444\n");
    r = silo::test::run_command(tool("silo-track") + q(dir / "huge.y4m") + " -l " + q(lib) + " -o " + q(dir / "o"));
    CHECK(r.exit_code == 1);
    CHECK(r.output.find("huge.y4m: frames of 5000 x 4000 are too large (limit 16 Mpixel)") != std::string::npos);
    CHECK(!fs::exists(dir / "o" / "report.json"));
    fs::remove_all(dir);
}

TEST_CASE("silo-track --refine: the refined track fits the masks better and is scored better; studies write their files") {
    const fs::path dir = silo::test::fresh_temp_dir("silo-track-refine");
    const fs::path lib = dir / "walk.silo", masks = dir / "masks";
    make_library_and_walk(lib, masks);
    const std::string common = " -l " + q(lib) + " --quiet --no-overlays --frames 22";
    auto r = silo::test::run_command(tool("silo-track") + q(masks) + common + " -o " + q(dir / "plain"));
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    r = silo::test::run_command(tool("silo-track") + q(masks) + common + " --refine --refine-evals 150 -o " + q(dir / "refined"));
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    const nlohmann::json plain = report_of(dir / "plain"), refined = report_of(dir / "refined");
    REQUIRE(refined.contains("refinement"));
    CHECK(refined["settings"]["refine"] == true);
    CHECK(refined["refinement"]["blocks"] == 3);
    CHECK(refined["refinement"]["mean_zeta_after"].get<double>() < refined["refinement"]["mean_zeta_before"].get<double>());
    CHECK(refined["mean_iou"].get<double>() > plain["mean_iou"].get<double>());
    auto rms = [&](const char* name) {
        const auto e = silo::test::run_command(tool("silo-eval") + q(dir / name / "points20.json") + " " +
                                               q(masks / "truth.json") + " --json --frames 0:21");
        REQUIRE_MESSAGE(e.exit_code == 0, e.output);
        return nlohmann::json::parse(e.output)["overall"]["horizontal"].get<double>();
    };
    const double h_plain = rms("plain"), h_refined = rms("refined");
    MESSAGE("horizontal RMS, 22 frames: chain " << h_plain << " px, refined " << h_refined << " px");
    CHECK(h_refined < h_plain);

    r = silo::test::run_command(tool("silo-track") + q(masks) + common +
                                " --study-convergence 50 --study-prefixes -o " + q(dir / "study"));
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    const auto conv = nlohmann::json::parse(silo::test::read_text(dir / "study" / "convergence.json"));
    const auto pre = nlohmann::json::parse(silo::test::read_text(dir / "study" / "prefixes.json"));
    CHECK(conv["runs"] == 50);
    REQUIRE(conv["distinct_solutions_per_frame"].size() == 22);
    CHECK(conv["distinct_solutions_per_frame"][21].get<double>() >= 1);
    CHECK(conv["distinct_solutions_per_frame"][21].get<double>() <= conv["distinct_solutions_per_frame"][1].get<double>());
    REQUIRE(pre["reach"].size() == 22);
    CHECK(pre["reach"][21] == 0); // the whole clip agrees with itself
    // Batch-only options refuse --online.
    r = silo::test::run_command(tool("silo-track") + q(masks) + common + " --online --refine -o " + q(dir / "x"));
    CHECK(r.exit_code != 0);
    CHECK(r.output.find("--refine") != std::string::npos);
    fs::remove_all(dir);
}

TEST_CASE("silo-stream: y4m on stdin through silo::frame_tracker prints silo-track --online's lines, byte for byte") {
    // Both segment with the online background model (stdin) and track online with their defaults:
    // the second-order chain, the body pass (calibrated on the first seconds, every pose fitted
    // to its mask), labels, smoothing.  silo-stream does all of it inside frame_tracker, silo-track
    // through silo::pipeline::clip_tracker.  silo-stream's line is silo-track's, then tracked and
    // the 20 points.  Twice: the body calibrated at the end of the stream (30 frames, shorter than
    // the 2 s window), and calibrated while streaming (a 0.4 s window), the lines after it fitted.
    const fs::path dir = silo::test::fresh_temp_dir("silo-stream");
    const fs::path lib = dir / "walk.silo", masks = dir / "masks";
    make_library_and_walk(lib, masks);
    make_video(masks, dir);
    auto lines = [](const std::string& text, bool header) {
        std::vector<std::string> out;
        std::istringstream in(text);
        std::string line;
        if (header) std::getline(in, line);
        while (std::getline(in, line)) out.push_back(line);
        return out;
    };
    for (const char* extra_arg : {"", " --calibration-seconds 0.4"}) {
        const std::string extra = extra_arg;
        CAPTURE(extra);
        const std::string input = "cat " + q(dir / "clip.y4m") + " | ";
        auto r = silo::test::run_command(input + tool("silo-track") + " - -l " + q(lib) + " --quiet --online" + extra + " -o " +
                                         q(dir / "online") + " --online-out " + q(dir / "track.csv"));
        REQUIRE_MESSAGE(r.exit_code == 0, r.output);
        r = silo::test::run_command(input + tool("silo-stream") + " -l " + q(lib) + extra + " > " + q(dir / "stream.csv"));
        REQUIRE_MESSAGE(r.exit_code == 0, r.output);
        const auto a = lines(silo::test::read_text(dir / "track.csv"), true), b = lines(silo::test::read_text(dir / "stream.csv"), false);
        REQUIRE(a.size() == 30);
        REQUIRE(b.size() == a.size());
        std::size_t same = 0;
        for (std::size_t f = 0; f < a.size(); ++f) {
            // silo-stream's line: silo-track's, then ",tracked" and 60 numbers.
            const std::string& s = b[f];
            std::size_t cut = s.size();
            for (int k = 0; k < 1 + 3 * int(silo::point_count); ++k) cut = s.rfind(',', cut - 1);
            CHECK_MESSAGE(s.substr(0, cut) == a[f], "frame " << f);
            same += s.substr(0, cut) == a[f];
        }
        CHECK(same == a.size());
        // The body pass ran: the report says so, and the fitted poses are not the chain's.
        const nlohmann::json rep = nlohmann::json::parse(silo::test::read_text(dir / "online" / "report.json"));
        CHECK(rep["fit"]["calibrated"] == true);
        r = silo::test::run_command(input + tool("silo-stream") + " -l " + q(lib) + extra + " --no-body > " + q(dir / "raw.csv"));
        REQUIRE_MESSAGE(r.exit_code == 0, r.output);
        CHECK(silo::test::read_text(dir / "raw.csv") != silo::test::read_text(dir / "stream.csv"));
    }
    auto r = silo::test::run_command(tool("silo-stream") + " -l " + q(lib) + " --storage < " + q(dir / "clip.y4m"));
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    CHECK(r.output.find("bytes for") != std::string::npos);
    CHECK(silo::test::run_command(tool("silo-stream") + " --help").output.find("Examples:") != std::string::npos);
}

TEST_CASE("silo-track: IoU over the tracked frames, apart clear of and at the image's edge; nothing drawn where nothing was tracked") {
    const fs::path dir = silo::test::fresh_temp_dir("silo-track-iou");
    const fs::path src = silo::test::source_dir();
    const fs::path lib = dir / "walk.silo", masks = dir / "masks", out = dir / "track";
    auto r = silo::test::run_command(tool("silo-pack") + q(src / "data/mocap/asf-amc/02/02_01.amc") + " --azimuths 12 --quiet -o " + q(lib));
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    // The walk; its first three frames moved left until the image's edge cuts the figure by 6 px
    // (a person entering), three frames made empty (nobody there).
    r = silo::test::run_command(tool("silo-render") + q(src / "data/eval/mocap/asf-amc/16/16_15.amc") +
                                " --frames 16 --azimuth 90 --size 320x240 --quiet -o " + q(masks));
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    std::string err;
    auto mask_name = [&](int f) {
        char name[32];
        std::snprintf(name, sizeof name, "mask_%05d.png", f);
        return (masks / name).string();
    };
    silo::io::image_read_options one_channel;
    one_channel.channels = 1;
    for (int f : {0, 1, 2}) {
        silo::io::image8 m;
        REQUIRE(silo::io::read_image(mask_name(f), m, one_channel));
        int xmin = m.width;
        for (int y = 0; y < m.height; ++y)
            for (int x = 0; x < m.width; ++x)
                if (m.pixels[std::size_t(y) * m.width + x]) xmin = std::min(xmin, x);
        REQUIRE(xmin < m.width);
        const int shift = xmin + 6;
        for (int y = 0; y < m.height; ++y)
            for (int x = 0; x < m.width; ++x)
                m.pixels[std::size_t(y) * m.width + x] = x + shift < m.width ? m.pixels[std::size_t(y) * m.width + x + shift] : 0;
        REQUIRE_MESSAGE(silo::io::write_png_file(mask_name(f), m, err), err);
    }
    silo::io::image8 blank;
    blank.width = 320;
    blank.height = 240;
    blank.channels = 1;
    blank.pixels.assign(320 * 240, 0);
    for (int f : {5, 6, 7}) REQUIRE_MESSAGE(silo::io::write_png_file(mask_name(f), blank, err), err);
    r = silo::test::run_command(tool("silo-track") + q(masks) + " -l " + q(lib) + " -o " + q(out) + " --quiet --summary");
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    const nlohmann::json rep = nlohmann::json::parse(silo::test::read_text(out / "report.json"));
    const auto& pf = rep["per_frame"];
    REQUIRE(pf.size() == 16);
    double sum = 0, clear = 0, edge = 0;
    std::size_t tracked = 0, nclear = 0, nedge = 0;
    for (const auto& p : pf) {
        if (p["status"] != "ok") {
            CHECK(p["iou"].get<double>() == 0.0); // nothing fitted, nothing scored
            continue;
        }
        ++tracked;
        sum += p["iou"].get<double>();
        (p["at_border"].get<bool>() ? edge : clear) += p["iou"].get<double>();
        ++(p["at_border"].get<bool>() ? nedge : nclear);
    }
    CHECK(tracked == 13);
    CHECK(nedge > 0);
    CHECK(nclear > 0);
    const auto& iou = rep["iou"];
    CHECK(iou["tracked"]["frames"] == tracked);
    CHECK(iou["clear_of_edge"]["frames"] == nclear);
    CHECK(iou["at_edge"]["frames"] == nedge);
    CHECK(iou["all_frames"]["frames"] == 16);
    CHECK(iou["tracked"]["mean"].get<double>() == doctest::Approx(sum / double(tracked)).epsilon(1e-5));
    CHECK(iou["clear_of_edge"]["mean"].get<double>() == doctest::Approx(clear / double(nclear)).epsilon(1e-5));
    CHECK(iou["at_edge"]["mean"].get<double>() == doctest::Approx(edge / double(nedge)).epsilon(1e-5));
    CHECK(iou["all_frames"]["mean"].get<double>() == doctest::Approx(sum / 16.0).epsilon(1e-5));
    CHECK(rep["mean_iou"].get<double>() == iou["tracked"]["mean"].get<double>());
    CHECK_MESSAGE(r.output.find("over 13 tracked frames") != std::string::npos, r.output);
    // An untracked frame's overlay is the mask alone: grey, no figure, no skeleton.
    silo::io::image8 ov;
    REQUIRE(silo::io::read_image((out / "overlays" / "overlay_00006.png").string(), ov));
    bool grey = true;
    for (std::size_t i = 0; i + 2 < ov.pixels.size(); i += 3) grey = grey && ov.pixels[i] == ov.pixels[i + 1] && ov.pixels[i] == ov.pixels[i + 2];
    CHECK(grey);
    fs::remove_all(dir);
}
