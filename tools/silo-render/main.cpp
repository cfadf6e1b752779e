// silo-render: render a motion-capture trial as a sequence of silhouette masks
// with ground truth - the input of the paper's synthetic experiment (§3.1).
//
//   silo-render MOCAP -o DIR [--azimuth A] [--elevation E] [--figure-height PX]
//               [--size WxH] [--every K] [--start F] [--frames N]
//               [--shape normal|thin|heavy] [--noise P] [--seed S]
//               [--body FILE.json|random:SEED|standard|mocap] [--parts ellipsoid|capsule]
//               [--girth F] [--dilate PX]
//
// The trial is retargeted onto the standard body model (so the rendered
// figure is the library's figure, in the chosen shape) and moved along the
// captured root trajectory, scaled with the figure.  DIR gets mask_00000.png,
// ... (0/255) and truth.json: per frame the 38 true parameters and the 20
// points of interest in the points20.json layout (pixels; x right, y down,
// origin at the top-left corner of the top-left pixel, depth along the line of
// sight, positive away from the camera).
// Foreign bodies (the tracker's test bench): --body retargets the trial onto
// another body instead (a body JSON, or one drawn from the anthropometric
// ranges, silo/body/random_body.hpp), so the truth is that body's joints;
// --parts, --girth and --dilate change only the drawn surface.  With any of the
// four, truth.json also holds "body" (the proportions, readable by --body) and
// "render" (the options); without them every output file is as before.
#include "common/cli.hpp"
#include "common/cli_options.hpp"

#include "silo/body/body_model.hpp"
#include "silo/body/body_shapes.hpp"
#include "silo/body/ortho_camera.hpp"
#include "silo/body/points_of_interest.hpp"
#include "silo/body/pose_parameters.hpp"
#include "silo/body/random_body.hpp"
#include "silo/body/render_silhouette.hpp"
#include "silo/features/distance_transform.hpp"
#include "silo/io/body_json.hpp"
#include "silo/io/image_io.hpp"
#include "silo/io/mocap_file.hpp"
#include "silo/io/mocap_landmarks.hpp"
#include "silo/io/motion_retarget.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <numbers>
#include <random>
#include <string>
#include <vector>

namespace {

constexpr const char* tool = "silo-render";

void print_help() {
    std::printf(
        "silo-render - render a mocap trial as silhouette masks with ground truth (paper §3.1)\n\n"
        "Usage:\n  silo-render MOCAP -o DIR [options]\n\n"
        "Options:\n"
        "  --azimuth A         camera azimuth in degrees about the vertical (default 90: the performer's left side)\n"
        "  --elevation E       camera elevation in degrees (default 0)\n"
        "  --figure-height PX  height of the standing figure in pixels (default 150)\n"
        "  --size WxH          image size (default 320x240)\n"
        "  --every K           use every K-th mocap frame (default 4: 120 fps capture -> 30 fps)\n"
        "  --start F           first mocap frame (default 0)\n"
        "  --frames N          number of output frames (default: to the end)\n"
        "  --shape S           normal, thin or heavy body (default normal)\n"
        "  --in-place          remove the horizontal root motion (the figure walks on the spot, as on a\n"
        "                      treadmill; the vertical motion stays); default: the clip's path is centred\n"
        "  --noise P           flip each pixel with probability P (segmentation noise, default 0)\n"
        "  --seed S            random seed for --noise (default 1)\n"
        "  --body B            retarget onto another body: a body JSON (silo-mocap body, report.json,\n"
        "                      truth.json), random:SEED (drawn within the anthropometric ranges, +-2 sd,\n"
        "                      the same body for the same seed), mocap (the capture skeletons' median) or\n"
        "                      standard (default: the library's figure); the truth is that body's joints.\n"
        "                      --figure-height is then the pixels of its stature; its outline is as tall as\n"
        "                      its proportions make it (mocap's about 4%% shorter than the standard's)\n"
        "  --parts P           ellipsoid (the library's elliptical extrusions, default) or capsule\n"
        "                      (circular sections of the same area, rounded ends)\n"
        "  --girth F           every cross-section times F (default 1; with --shape, both apply)\n"
        "  --dilate PX         grow the mask by PX pixels (a disk; loose clothes); the truth is unchanged\n"
        "  --asf SKEL.asf      skeleton for an AMC file that has none beside it\n"
        "  --sheet N           instead of a sequence: frame --start from N azimuths (from --azimuth, evenly\n"
        "                      spaced), as one contact-sheet PNG DIR/views.png (a check of the renderer)\n"
        "  --quiet             no progress bar or summary\n\n"
        "With --body, --parts, --girth or --dilate, truth.json also records \"body\" (its proportions) and\n"
        "\"render\" (these options).\n\n"
        "Examples:\n  silo-render 16_15.amc -o out/walk-side --frames 100\n"
        "  silo-render 16_15.amc -o out/walk-b7 --frames 100 --size 480x240 --body random:7 --parts capsule --dilate 2\n");
}

/// Grow a mask by a disk of `radius` pixels: a pixel is set when its centre lies within `radius` of
/// a set pixel's centre (exact Euclidean distance transform of the set pixels).
void dilate_mask(std::vector<std::uint8_t>& mask, int width, int height, double radius, std::vector<float>& dist_sq,
                 std::vector<std::byte>& workspace) {
    dist_sq.resize(mask.size());
    workspace.resize(silo::distance_transform_workspace_bytes(width, height));
    silo::distance_transform_sq(silo::mask_view{mask.data(), width, height}, workspace,
                                silo::mutable_float_view{dist_sq.data(), width, height});
    const double r2 = radius * radius;
    for (std::size_t i = 0; i < mask.size(); ++i)
        if (double(dist_sq[i]) <= r2) mask[i] = 255;
}

bool parse_size(const std::string& s, int& w, int& h) {
    const auto x = s.find('x');
    if (x == std::string::npos) return false;
    char* e1 = nullptr;
    char* e2 = nullptr;
    // Named strings: the end pointers point into them, so they must outlive the checks below.
    const std::string sw = s.substr(0, x), sh = s.substr(x + 1);
    const long a = std::strtol(sw.c_str(), &e1, 10), b = std::strtol(sh.c_str(), &e2, 10);
    if (sw.empty() || sh.empty() || !e1 || *e1 || !e2 || *e2 || a < 8 || b < 8 || a > 8192 || b > 8192) return false;
    w = int(a);
    h = int(b);
    return true;
}

} // namespace

int main(int argc, char** argv) {
    std::string input, out_dir, asf;
    double azimuth_deg = 90, elevation_deg = 0, figure_h = 150, noise = 0, girth = 1, dilate_px = 0;
    std::string body_spec; // empty: the standard body
    silo::part_profile profile = silo::part_profile::extrusion;
    bool foreign = false;  // any of --body, --parts, --girth, --dilate: truth.json records the body
    int width = 320, height = 240;
    long every = 4, start = 0, frames = -1, seed = 1, sheet = 0;
    bool quiet = false, in_place = false;
    silo::body_shape shape = silo::body_shape::normal;
    namespace cl = silo::cli;
    cl::tool_app app;
    cl::add_string(app, "-o,--output", out_dir, "-o needs DIR");
    cl::add_number(app, "--azimuth", azimuth_deg, -3600, 3600, "--azimuth needs degrees");
    cl::add_number(app, "--elevation", elevation_deg, -89, 89, "--elevation needs degrees in -89..89");
    cl::add_number(app, "--figure-height", figure_h, 8, 4096, "--figure-height needs 8..4096 pixels");
    const std::string size_needs = "--size needs WxH, e.g. 320x240";
    cl::add_value(
        app, "--size",
        [&](const std::string& v) {
            if (!parse_size(v, width, height)) throw cl::usage_failure(size_needs);
        },
        size_needs);
    cl::add_number(app, "--every", every, 1, 1000, "--every needs 1..1000");
    cl::add_number(app, "--start", start, 0, 100000000, "--start needs a frame >= 0");
    cl::add_number(app, "--frames", frames, 1, 100000000, "--frames needs N >= 1");
    cl::add_number(app, "--noise", noise, 0, 1, "--noise needs a probability 0..1");
    cl::add_number(app, "--sheet", sheet, 1, 360, "--sheet needs 1..360 views");
    cl::add_number(app, "--seed", seed, 0, double(1L << 40), "--seed needs an integer");
    const std::string shape_needs = "--shape needs normal, thin or heavy";
    cl::add_value(
        app, "--shape",
        [&](const std::string& s) {
            if (s == "normal") shape = silo::body_shape::normal;
            else if (s == "thin") shape = silo::body_shape::thin;
            else if (s == "heavy") shape = silo::body_shape::heavy;
            else throw cl::usage_failure(shape_needs);
        },
        shape_needs);
    const std::string body_needs = "--body needs FILE.json, random:SEED, mocap or standard";
    cl::add_value(
        app, "--body",
        [&](const std::string& v) {
            if (v.empty()) throw cl::usage_failure(body_needs);
            body_spec = v;
            foreign = true;
        },
        body_needs);
    const std::string parts_needs = "--parts needs ellipsoid or capsule";
    cl::add_value(
        app, "--parts",
        [&](const std::string& s) {
            if (s == "ellipsoid") profile = silo::part_profile::extrusion;
            else if (s == "capsule") profile = silo::part_profile::capsule;
            else throw cl::usage_failure(parts_needs);
            foreign = true;
        },
        parts_needs);
    cl::add_number(app, "--girth", 0.2, 4, "--girth needs a factor 0.2..4", [&](double x) {
        girth = x;
        foreign = true;
    });
    cl::add_number(app, "--dilate", 0, 100, "--dilate needs 0..100 pixels", [&](double x) {
        dilate_px = x;
        foreign = true;
    });
    cl::add_string(app, "--asf", asf, "--asf needs SKEL.asf");
    cl::add_flag(app, "-q,--quiet", quiet);
    cl::add_flag(app, "--in-place", in_place);
    std::vector<std::string> inputs;
    if (auto rc = cl::parse(app, tool, argc, argv, print_help, &inputs)) return *rc;
    if (inputs.size() > 1) return cl::usage_error(tool, "more than one input file");
    if (!inputs.empty()) input = inputs[0];
    if (input.empty()) return silo::cli::usage_error(tool, "missing MOCAP input");
    if (out_dir.empty()) return silo::cli::usage_error(tool, "missing -o DIR");

    silo::io::motion m;
    silo::io::mocap_file_options mo;
    mo.asf_path = asf;
    if (const auto r = silo::io::read_mocap_file(input, m, mo); !r) return silo::cli::fail(tool, r.description());
    silo::io::mocap_landmark_map map;
    std::string err;
    if (!silo::io::map_landmarks(m, map, err)) return silo::cli::fail(tool, err); // err names the file
    std::vector<silo::landmark_set> lms;
    silo::io::motion_landmarks(m, map, lms);
    // The body the trial is retargeted onto: its joints are the truth.
    silo::body_proportions body = silo::standard_body_proportions();
    silo::body_dimensions dims = silo::standard_body_dimensions();
    if (!body_spec.empty() && body_spec != "standard") {
        if (body_spec == "mocap") {
            body = silo::mocap_convention_proportions();
        } else if (body_spec.rfind("random:", 0) == 0) {
            char* e = nullptr;
            const std::string digits = body_spec.substr(7);
            const unsigned long long s = std::strtoull(digits.c_str(), &e, 10);
            if (digits.empty() || !e || *e || digits[0] == '-')
                return silo::cli::usage_error(tool, "--body random:SEED needs a non-negative integer seed");
            body = silo::random_body_proportions(std::uint64_t(s));
        } else if (const auto r = silo::io::read_body_json(body_spec, body); !r) {
            return silo::cli::fail(tool, r.description());
        }
        dims = silo::make_body_dimensions(body);
    }
    // --girth scales the drawn surface only; the recorded body is the one given (so that truth.json
    // with the same options draws the same figure again).
    silo::body_dimensions drawn = dims;
    if (girth != 1)
        for (auto& r : drawn.radii) {
            r.proximal_u *= girth;
            r.proximal_v *= girth;
            r.distal_u *= girth;
            r.distal_v *= girth;
        }
    std::vector<silo::pose_vector> poses;
    silo::io::retarget_frames(dims, lms, poses);
    if (poses.empty() || std::size_t(start) >= poses.size())
        return silo::cli::fail(tool, input + ": no frames at or after --start " + std::to_string(start));
    // Metres per file unit: the standard figure's (K of the standard body over the capture's), for
    // another body scaled with its K, so the root path keeps step with that body's legs.
    double unit_m = silo::io::standard_height_scale(lms);
    if (!body_spec.empty())
        unit_m *= silo::kinematic_height(dims) / silo::kinematic_height(silo::standard_body_dimensions());

    std::error_code ec;
    std::filesystem::create_directories(out_dir, ec);
    if (ec) return silo::cli::fail(tool, "cannot create " + out_dir + ": " + ec.message());

    const double scale = figure_h / dims.stature;
    const double az = azimuth_deg * std::numbers::pi / 180.0, el = elevation_deg * std::numbers::pi / 180.0;
    silo::ortho_camera cam{az, el, scale, 0.5 * width, 0.5 * height};
    // Root path: centred on the midpoint of the rendered stretch (so a walk stays in view as long as
    // possible), vertical position relative to the first frame's; --in-place drops the horizontal part.
    auto pelvis_at = [&](long f) { return Eigen::Vector3d(lms[std::size_t(f)].points[silo::index(silo::point_of_interest::pelvis)] * unit_m); };
    long last = start;
    for (long f = start, k = 0; f < long(poses.size()) && (frames < 0 || k < frames); f += every, ++k) last = f;
    Eigen::Vector3d pelvis0 = 0.5 * (pelvis_at(start) + pelvis_at(last));
    pelvis0.y() = pelvis_at(start).y();
    std::vector<std::uint8_t> mask(std::size_t(width) * height);
    std::vector<float> dilate_dist;
    std::vector<std::byte> dilate_ws;
    auto draw = [&](const std::array<silo::part_shape, silo::body_part_count>& shapes, const silo::ortho_camera& c) {
        std::fill(mask.begin(), mask.end(), std::uint8_t(0));
        silo::render_silhouette(shapes, c, {mask.data(), width, height});
        if (dilate_px > 0) dilate_mask(mask, width, height, dilate_px, dilate_dist, dilate_ws);
    };
    std::mt19937_64 rng{static_cast<std::uint64_t>(seed)};
    std::bernoulli_distribution flip(noise);

    if (sheet > 0) {
        // One pose from many azimuths, in a grid with 2-pixel grey gutters.
        const int cols = int(std::ceil(std::sqrt(double(sheet))));
        const int rows = int((sheet + cols - 1) / cols);
        const int gw = cols * (width + 2) + 2, gh = rows * (height + 2) + 2;
        std::vector<std::uint8_t> grid(std::size_t(gw) * gh, 96);
        silo::body_pose_frames fk;
        silo::forward_kinematics(dims, poses[std::size_t(start)], fk);
        std::array<silo::part_shape, silo::body_part_count> shapes;
        silo::body_part_shapes(drawn, fk, shapes, shape, profile);
        for (long v = 0; v < sheet; ++v) {
            silo::ortho_camera c2 = cam;
            c2.azimuth = az + 2.0 * std::numbers::pi * double(v) / double(sheet);
            draw(shapes, c2);
            const int ox = 2 + int(v % cols) * (width + 2), oy = 2 + int(v / cols) * (height + 2);
            for (int y = 0; y < height; ++y)
                for (int x = 0; x < width; ++x) grid[std::size_t(oy + y) * gw + ox + x] = mask[std::size_t(y) * width + x];
        }
        std::string png;
        if (!silo::io::encode_png(grid.data(), gw, gh, 1, gw, png)) return silo::cli::fail(tool, "PNG encoding failed");
        const std::string path = (std::filesystem::path(out_dir) / "views.png").string();
        if (!silo::cli::write_file_atomic(path, png, err)) return silo::cli::fail(tool, err);
        if (!quiet) std::fprintf(stderr, "%s: wrote %ld views of frame %ld to %s\n", tool, sheet, start, path.c_str());
        return 0;
    }

    std::size_t count = 0;
    for (long f = start; f < long(poses.size()) && (frames < 0 || long(count) < frames); f += every) ++count;
    std::string truth = "{\"names\": [";
    for (std::size_t k = 0; k < silo::point_count; ++k) {
        if (k) truth += ", ";
        silo::cli::append_json_string(truth, silo::point_names[k]);
    }
    truth += "], \"units\": \"px\",\n \"source\": ";
    silo::cli::append_json_string(truth, std::filesystem::path(input).filename().string());
    truth += ", \"azimuth_deg\": ";
    silo::cli::append_double(truth, azimuth_deg);
    truth += ", \"elevation_deg\": ";
    silo::cli::append_double(truth, elevation_deg);
    truth += ", \"figure_height_px\": ";
    silo::cli::append_double(truth, figure_h);
    truth += std::string(", \"in_place\": ") + (in_place ? "true" : "false");
    truth += ", \"shape\": \"" + std::string(silo::to_string(shape)) + "\", \"every\": " + std::to_string(every) +
             ", \"start\": " + std::to_string(start) + ", \"noise\": ";
    silo::cli::append_double(truth, noise);
    if (foreign) {
        truth += ",\n \"render\": {\"body\": ";
        silo::cli::append_json_string(truth, body_spec.empty() ? std::string("standard") : body_spec);
        truth += ", \"parts\": \"" + std::string(silo::to_string(profile)) + "\", \"girth\": ";
        silo::cli::append_double(truth, girth);
        truth += ", \"dilate_px\": ";
        silo::cli::append_double(truth, dilate_px);
        truth += "},\n \"body\": " + silo::io::body_proportions_json(body);
    }
    truth += ",\n \"parameter_names\": [";
    for (std::size_t k = 0; k < silo::pose_parameter_count; ++k) {
        if (k) truth += ", ";
        silo::cli::append_json_string(truth, silo::pose_parameter_names[k]);
    }
    truth += "],\n \"frames\": [\n";

    silo::cli::progress bar("rendering", count, quiet);
    std::size_t n = 0;
    std::size_t clipped = 0;
    for (long f = start; f < long(poses.size()) && (frames < 0 || long(n) < frames); f += every, ++n) {
        const silo::pose_vector& q = poses[std::size_t(f)];
        silo::body_pose_frames fk;
        silo::forward_kinematics(dims, q, fk);
        // Move the figure along the captured root path (horizontal plane and height).
        Eigen::Vector3d pelvis = pelvis_at(f) - pelvis0;
        if (in_place) pelvis.x() = pelvis.z() = 0.0;
        std::array<silo::part_shape, silo::body_part_count> shapes;
        silo::body_part_shapes(drawn, fk, shapes, shape, profile);
        for (auto& s : shapes) {
            s.a += pelvis;
            s.b += pelvis;
        }
        draw(shapes, cam);
        for (int x = 0; x < width; ++x)
            if (mask[std::size_t(x)] || mask[std::size_t(height - 1) * width + x]) ++clipped;
        if (noise > 0)
            for (auto& px : mask)
                if (flip(rng)) px = px ? 0 : 255;
        std::string png;
        if (!silo::io::encode_png(mask.data(), width, height, 1, width, png)) return silo::cli::fail(tool, "PNG encoding failed");
        char name[64];
        std::snprintf(name, sizeof name, "mask_%05zu.png", n);
        if (!silo::cli::write_file_atomic((std::filesystem::path(out_dir) / name).string(), png, err))
            return silo::cli::fail(tool, err);
        // Truth: the pose as seen by this camera (yaw relative to the camera azimuth, image mapping).
        silo::pose_vector t = q;
        t[int(silo::index(silo::pose_parameter::torso_yaw))] -= az;
        const Eigen::Vector3d pc = cam.project(pelvis);
        t[int(silo::index(silo::pose_parameter::image_tx))] = pc.x();
        t[int(silo::index(silo::pose_parameter::image_ty))] = pc.y();
        t[int(silo::index(silo::pose_parameter::image_scale))] = scale;
        truth += n ? ",\n  {\"index\": " : "  {\"index\": ";
        truth += std::to_string(n) + ", \"mocap_frame\": " + std::to_string(f) + ", \"parameters\": [";
        for (int k = 0; k < int(silo::pose_parameter_count); ++k) {
            if (k) truth += ", ";
            silo::cli::append_double(truth, t[k], 8);
        }
        truth += "], \"points\": [";
        for (std::size_t k = 0; k < silo::point_count; ++k) {
            const Eigen::Vector3d p = cam.project(fk.points[k] + pelvis);
            truth += k ? ", [" : "[";
            silo::cli::append_double(truth, p.x(), 7);
            truth += ", ";
            silo::cli::append_double(truth, p.y(), 7);
            truth += ", ";
            silo::cli::append_double(truth, p.z(), 7);
            truth += "]";
        }
        truth += "]}";
        bar.update(n + 1);
    }
    bar.finish();
    truth += "\n ]}\n";
    if (!silo::cli::write_file_atomic((std::filesystem::path(out_dir) / "truth.json").string(), truth, err))
        return silo::cli::fail(tool, err);
    if (!quiet) {
        std::fprintf(stderr, "%s: wrote %zu masks (%dx%d) and truth.json to %s\n", tool, n, width, height, out_dir.c_str());
        if (clipped) std::fprintf(stderr, "%s: warning: the figure touches the top or bottom edge in some frames\n", tool);
    }
    return 0;
}
