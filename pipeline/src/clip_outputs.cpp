// What a tracked clip becomes (silo/pipeline/clip_outputs.hpp).
#include "silo/pipeline/clip_outputs.hpp"

#include "silo/body/body_model.hpp"
#include "silo/body/points_of_interest.hpp"
#include "silo/io/image_io.hpp"
#include "silo/io/overlay.hpp"
#include "silo/io/svg_plot.hpp"
#include "silo/io/text_output.hpp"
#include "silo/io/track_export.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>

namespace silo::pipeline {

namespace {
constexpr std::size_t d = silo::pose_parameter_count;
using silo::io::append_double;
using silo::io::append_json_string;
const char* yes(bool b) { return b ? "true" : "false"; }
} // namespace

bool measure_agreement(const clip_track& track, clip_agreement& out, const agreement_visitor& visit) {
    const std::size_t n = track.size();
    const int width = track.width, height = track.height;
    out = {};
    out.iou.assign(n, 0.0);
    out.at_border.assign(n, 0);
    out.tracked.assign(n, 0);
    std::vector<std::uint8_t> mask, fitted;
    for (std::size_t f = 0; f < n; ++f) {
        out.tracked[f] = track.tracked(f);
        track.masks.decode(f, mask);
        if (out.tracked[f]) silo::io::pose_silhouette_mask(track.body, track.poses[f], width, height, fitted);
        else fitted.assign(std::size_t(width) * std::size_t(height), 0);
        std::size_t inter = 0, uni = 0;
        for (std::size_t i = 0; i < fitted.size(); ++i) {
            const bool a = mask[i] != 0, b = fitted[i] != 0;
            inter += a && b;
            uni += a || b;
        }
        out.iou[f] = out.tracked[f] && uni ? double(inter) / double(uni) : 0.0;
        bool border = false;
        for (int y = 0; y < height && !border; ++y)
            border = mask[std::size_t(y) * std::size_t(width)] || mask[std::size_t(y) * std::size_t(width) + std::size_t(width) - 1];
        for (int x = 0; x < width && !border; ++x)
            border = mask[std::size_t(x)] || mask[std::size_t(height - 1) * std::size_t(width) + std::size_t(x)];
        out.at_border[f] = border;
        out.summary.add(out.iou[f], out.tracked[f] != 0, border);
        if (visit && !visit(f, mask, fitted)) return false;
    }
    return true;
}

bool draw_agreement(const clip_track& track, const overlay_options& o, clip_agreement& out, pipeline_error& error) {
    namespace fs = std::filesystem;
    const std::size_t n = track.size();
    const int width = track.width, height = track.height;
    const fs::path dir(o.dir);
    std::error_code ec;
    for (const char* sub : {"overlays", "fitted"}) {
        if (sub[0] == 'o' ? !o.overlays : !o.save_fitted) continue;
        fs::create_directories(dir / sub, ec);
        if (ec) return error.set("cannot create " + (dir / sub).string() + ": " + ec.message());
    }
    std::vector<silo::io::image8> sheet;
    const std::size_t sheet_count = std::min<std::size_t>(n, 16);
    silo::io::image8 img;
    silo::io::frame fr;
    std::string png, err;
    auto draw = [&](std::size_t f, const std::vector<std::uint8_t>& observed, const std::vector<std::uint8_t>& fitted) {
        if (o.save_fitted) {
            char name[40];
            std::snprintf(name, sizeof name, "fitted_%06lld.png", static_cast<long long>(track.frames[f].number));
            if (!silo::io::encode_png(fitted.data(), width, height, 1, width, png) ||
                !silo::io::write_file_atomic((dir / "fitted" / name).string(), png, err))
                return error.set(err.empty() ? "cannot encode the fitted silhouette of frame " + std::to_string(f) : err);
        }
        if (!o.overlays) return true;
        img.width = width;
        img.height = height;
        if (!o.frames) {
            img.channels = 1;
            img.pixels = observed;
        } else {
            bool got = false;
            if (const auto r = o.frames->next(fr, got); !r) return error.set(r.description());
            if (!got || fr.width != width || fr.height != height)
                return error.set(o.input_name + " gave different frames on the second reading");
            img.channels = 3;
            img.pixels = fr.rgb;
        }
        silo::io::image8 ov;
        silo::io::overlay_style style;
        style.silhouette = style.skeleton = track.tracked(f); // nothing drawn where nothing was tracked
        if (!silo::io::render_pose_overlay(img, track.body, track.poses[f], ov, err, style)) return error.set(err);
        char name[64];
        std::snprintf(name, sizeof name, "overlay_%05zu.png", f);
        if (!silo::io::write_png_file((dir / "overlays" / name).string(), ov, err)) return error.set(err);
        if (sheet_count && (f * sheet_count) / n != ((f + 1) * sheet_count) / n) sheet.push_back(std::move(ov));
        if (o.progress) o.progress(f + 1, n);
        return true;
    };
    if (!measure_agreement(track, out, draw)) return false;
    if (o.overlays && !sheet.empty()) {
        silo::io::image8 contact;
        if (!silo::io::make_contact_sheet(sheet, contact, err) || !silo::io::write_png_file((dir / "overlays.png").string(), contact, err))
            return error.set(err);
    }
    return true;
}

bool place_in_world(const clip_track& track, const clip_agreement& agreement, const world_stage_options& options,
                    world_stage_result& out, std::string& error) {
    const std::size_t n = track.size();
    std::vector<std::uint8_t> cut_flags(n);
    std::vector<std::size_t> numbers(n);
    std::vector<Eigen::Vector2d> bottoms(n, Eigen::Vector2d::Constant(std::nan(""))); // observed lowest point
    for (std::size_t f = 0; f < n; ++f) {
        cut_flags[f] = agreement.at_border[f];
        numbers[f] = f;
        const silo::silhouette_frame& box = track.frames[f].report.frame;
        if (agreement.tracked[f] && box.height > 0) bottoms[f] = {box.centre_x, box.centre_y + 0.5 * box.height};
    }
    return world_stage(track.body, track.poses, agreement.tracked, cut_flags, bottoms, numbers, track.fps, options, out, error);
}

std::string pose_csv_header() {
    std::string csv = "frame";
    for (const auto name : silo::pose_parameter_names) {
        csv += ',';
        csv += name;
    }
    csv += '\n';
    return csv;
}

void append_pose_csv_row(std::string& csv, std::size_t frame, const silo::pose_vector& pose) {
    csv += std::to_string(frame);
    for (std::size_t j = 0; j < d; ++j) {
        char buf[32];
        std::snprintf(buf, sizeof buf, ",%.9g", pose[int(j)]);
        csv += buf;
    }
    csv += '\n';
}

std::string poses_csv(const clip_track& track) {
    std::string csv = pose_csv_header();
    for (std::size_t f = 0; f < track.size(); ++f) append_pose_csv_row(csv, f, track.poses[f]);
    return csv;
}

std::string points20_json(const clip_track& track, std::string_view source, std::string_view library) {
    std::string pts = "{\"names\": [";
    for (std::size_t k = 0; k < silo::point_count; ++k) {
        if (k) pts += ", ";
        append_json_string(pts, silo::point_names[k]);
    }
    pts += "], \"units\": \"px\", \"source\": ";
    append_json_string(pts, source);
    pts += ", \"library\": ";
    append_json_string(pts, library);
    pts += ",\n \"frames\": [\n";
    for (std::size_t f = 0; f < track.size(); ++f) {
        const silo::pose_vector& q = track.poses[f];
        silo::body_pose_frames fk;
        silo::forward_kinematics(track.body, q, fk);
        const double s = q[silo::index(silo::pose_parameter::image_scale)];
        const double tx = q[silo::index(silo::pose_parameter::image_tx)], ty = q[silo::index(silo::pose_parameter::image_ty)];
        pts += f ? ",\n  {\"index\": " : "  {\"index\": ";
        pts += std::to_string(f) + ", \"number\": " + std::to_string(track.frames[f].number);
        if (!track.frames[f].file.empty()) {
            pts += ", \"file\": ";
            append_json_string(pts, std::filesystem::path(track.frames[f].file).filename().string());
        }
        pts += std::string(", \"tracked\": ") + yes(track.tracked(f)) + ", \"points\": [";
        for (std::size_t k = 0; k < silo::point_count; ++k) {
            const Eigen::Vector3d& p = fk.points[k];
            pts += k ? ", [" : "[";
            append_double(pts, tx + s * p.x(), 7);
            pts += ", ";
            append_double(pts, ty - s * p.y(), 7);
            pts += ", ";
            append_double(pts, -s * p.z(), 7);
            pts += "]";
        }
        pts += "]}";
    }
    pts += "\n ]}\n";
    return pts;
}

bool write_animation(const clip_track& track, const world_stage_result& world, const std::string& dir, bool gltf_text,
                     std::string& error) {
    const std::filesystem::path out(dir);
    if (!silo::io::write_trajectory_csv((out / "trajectory.csv").string(), world.trajectory, error)) return false;
    silo::io::track_motion motion;
    motion.dimensions = world.body;
    motion.poses = world.poses;
    motion.root_positions = world.roots;
    motion.fps = track.fps;
    silo::io::track_gltf_options go;
    if (!silo::io::write_track_gltf(motion, (out / "track.glb").string(), go, error)) return false;
    if (gltf_text) {
        go.container = silo::io::gltf_container::gltf_with_bin;
        if (!silo::io::write_track_gltf(motion, (out / "track.gltf").string(), go, error)) return false;
    }
    return silo::io::write_track_bvh(motion, (out / "track.bvh").string(), {}, error);
}

bool write_energy_svg(const clip_track& track, const clip_agreement& agreement, const std::string& path,
                      const std::string& title, std::string& error) {
    std::vector<silo::io::plot_series> series(3);
    series[0].name = "zeta (silhouette mismatch, px)";
    series[1].name = "lambda x Delta (motion, px)";
    series[2].name = "1 - IoU (x 10)";
    for (std::size_t f = 0; f < track.size(); ++f) {
        const bool real = track.tracked(f);
        series[0].values.push_back(real ? track.frames[f].zeta : std::nan(""));
        series[1].values.push_back(real ? track.chain.lambda * track.frames[f].motion : std::nan(""));
        series[2].values.push_back(10.0 * (1.0 - agreement.iou[f]));
    }
    silo::io::plot_options po;
    po.title = title;
    return silo::io::write_plot_svg(path, series, error, po);
}

report_context report_context_for(const clip_input& in, const std::string& library_path, const silo::pose_library_view& lib) {
    report_context c;
    c.input = in.name();
    c.library = library_path;
    c.input_kind = to_string(in.kind());
    const bool masks = in.kind() == input_kind::masks;
    const segmentation_pipeline& seg = in.segmentation();
    c.background = masks ? "none" : seg.mode_name();
    c.library_views = lib.views().size();
    c.library_neighbours = lib.neighbours().max_neighbours();
    c.seconds_segment_decode = masks ? 0.0 : seg.timings().decode;
    c.seconds_segment = masks ? 0.0 : seg.timings().segment + seg.timings().model;
    return c;
}

double tracking_fps(const clip_track& track) {
    const auto& s = track.seconds;
    const double core = s.track + s.chain + s.fit + s.smooth + s.refine;
    return core > 0 ? double(track.size()) / core : 0.0;
}

std::string report_json(const clip_track& track, const clip_options& o, const clip_agreement& agreement,
                        const world_stage_result& world, const world_stage_options& wopt, const report_context& c) {
    const std::size_t n = track.size();
    const silo::tracker_options& topt = track.chain;
    const bool online = o.online.enabled;
    std::string rep = "{\"input\": ";
    append_json_string(rep, c.input);
    rep += ", \"library\": ";
    append_json_string(rep, c.library);
    rep += ", \"input_kind\": \"" + c.input_kind + "\", \"background\": \"" + c.background + "\", \"overlay_on\": \"" +
           c.overlay_on + "\"";
    rep += ", \"library_views\": " + std::to_string(c.library_views);
    rep += ", \"frames\": " + std::to_string(n) + ", \"skipped_frames\": " + std::to_string(track.skipped);
    rep += ", \"width\": " + std::to_string(track.width) + ", \"height\": " + std::to_string(track.height);
    rep += ",\n \"settings\": {\"hits\": " + std::to_string(topt.lookup.hits) + ", \"kinetic_jumps\": " + yes(topt.kinetic_jumps) +
           ", \"lambda\": ";
    append_double(rep, topt.lambda, 6);
    rep += std::string(", \"second_order\": ") + yes(topt.second_order) + ", \"lambda2\": ";
    append_double(rep, topt.lambda2, 6);
    rep += std::string(", \"smooth\": ") + yes(o.smooth.enabled) + ", \"block\": " + std::to_string(o.smooth.spline.block_length) +
           ", \"overlap\": " + std::to_string(o.smooth.spline.overlap) + ", \"oracle\": " + yes(o.oracle != nullptr) +
           ", \"refine\": " + yes(o.refine.enabled) + ", \"refine_evaluations\": " +
           std::to_string(o.refine.refine.search.max_evaluations) + ", \"restricted\": " + yes(topt.restricted.enabled) +
           ", \"full_scan_every\": " + std::to_string(topt.restricted.full_scan_every) +
           ", \"library_neighbours\": " + std::to_string(c.library_neighbours) + ", \"fps\": ";
    append_double(rep, track.fps, 6);
    rep += std::string(", \"lookup_memory\": \"") + (topt.lookup.per_view ? "per-view" : "bounded") + "\"";
    rep += std::string(", \"online\": ") + yes(online);
    if (online) {
        rep += ", \"delay_seconds\": ";
        append_double(rep, c.delay_seconds, 6);
        rep += ", \"delay_frames\": " + std::to_string(track.delay_frames) +
               ", \"lines_printed_while_streaming\": " + std::to_string(track.lines_while_streaming);
    }
    rep += "}";
    if (o.refine.enabled) {
        const refine_track_report& r = track.refinement;
        rep += ",\n \"refinement\": {\"blocks\": " + std::to_string(r.blocks) + ", \"evaluations\": " + std::to_string(r.evaluations) +
               ", \"mean_zeta_before\": ";
        append_double(rep, r.before, 6);
        rep += ", \"mean_zeta_after\": ";
        append_double(rep, r.after, 6);
        rep += "}";
    }
    if (o.body.calibrate || o.body.fit_frames) {
        const fit_track_report& f = track.fit;
        rep += ",\n \"fit\": {\"calibrated\": " + std::string(yes(o.body.calibrate)) +
               ", \"calibration_frames\": " + std::to_string(f.calibration_frames) +
               ", \"fitted_frames\": " + std::to_string(f.fitted_frames) + ", \"zeta_before\": ";
        append_double(rep, f.zeta_before, 6);
        rep += ", \"zeta_after\": ";
        append_double(rep, f.zeta_after, 6);
        rep += ", \"calibration_zeta_before\": ";
        append_double(rep, f.calibration.zeta_before, 6);
        rep += ", \"calibration_zeta_after\": ";
        append_double(rep, f.calibration.zeta_after, 6);
        rep += ", \"seconds_calibration\": ";
        append_double(rep, f.seconds_calibration, 6);
        rep += ", \"seconds_frames\": ";
        append_double(rep, f.seconds_frames, 6);
        rep += ", \"seconds_second_pass\": ";
        append_double(rep, track.seconds.second_pass, 6);
        rep += ", \"second_pass_hits\": " + std::to_string(track.second_pass_hits) + "}";
    }
    rep += std::string(",\n \"labels\": {\"relabel\": ") + yes(track.relabelled) +
           ", \"strides\": " + yes(track.relabelled && o.labels.limbs.strides) +
           ", \"lag_frames\": " + std::to_string(track.relabelled ? o.labels.lag : 0) +
           ", \"legs_exchanged_frames\": " + std::to_string(track.labels.swapped_legs) +
           ", \"arms_exchanged_frames\": " + std::to_string(track.labels.swapped_arms) + "}";
    {
        const silo::body_proportions bp = silo::measure_proportions(track.body);
        const auto a = bp.as_array();
        rep += ",\n \"body\": {";
        for (std::size_t i = 0; i < a.size(); ++i) {
            rep += i ? ", \"" : "\"";
            rep += std::string(silo::body_proportion_names[i]) + "\": ";
            append_double(rep, a[i], 6);
        }
        rep += "}";
    }
    const auto& s = track.seconds;
    rep += ",\n \"seconds\": {\"read\": ";
    append_double(rep, c.seconds_read, 6);
    rep += ", \"track\": ";
    append_double(rep, s.track, 6);
    rep += ", \"decode\": ";
    append_double(rep, s.chain, 6);
    rep += ", \"smooth\": ";
    append_double(rep, s.smooth, 6);
    rep += ", \"overlays_and_iou\": ";
    append_double(rep, c.seconds_overlays, 6);
    rep += ", \"export\": ";
    append_double(rep, c.seconds_export, 6);
    rep += ", \"refine\": ";
    append_double(rep, s.refine, 6);
    rep += ", \"fit\": ";
    append_double(rep, s.fit, 6);
    rep += ", \"world\": ";
    append_double(rep, c.seconds_world, 6);
    rep += ", \"segment_decode\": ";
    append_double(rep, c.seconds_segment_decode, 6);
    rep += ", \"segment\": ";
    append_double(rep, c.seconds_segment, 6);
    rep += "}, \"tracking_fps\": ";
    append_double(rep, tracking_fps(track), 6);
    rep += ", \"tracker_storage_bytes\": " + std::to_string(track.tracker_storage_bytes);
    if (online) rep += ", \"frame_tracker_storage_bytes\": " + std::to_string(track.frame_tracker_storage_bytes);
    double sum_zeta = 0, sum_motion = 0;
    for (const auto& l : track.frames) {
        sum_zeta += l.zeta;
        sum_motion += l.motion;
    }
    rep += ",\n \"energy\": {\"zeta\": ";
    append_double(rep, sum_zeta, 8);
    rep += ", \"motion\": ";
    append_double(rep, sum_motion, 8);
    rep += ", \"total\": ";
    append_double(rep, sum_zeta + topt.lambda * sum_motion, 8);
    // Fitted-vs-observed IoU over the tracked frames (an untracked frame has nothing to compare), and
    // apart over those whose silhouette is clear of the image's edge and those it touches (entering,
    // leaving: a partial silhouette); "all_frames" counts untracked frames as 0, as mean_iou once did.
    rep += "}, \"mean_iou\": ";
    append_double(rep, agreement.summary.tracked.mean(), 6);
    rep += ", \"iou\": " + agreement.summary.json();
    double examined = 0;
    for (const auto& l : track.frames) examined += double(l.report.examined);
    rep += ", \"mean_examined_fraction\": ";
    append_double(rep, n && c.library_views ? examined / double(n) / double(c.library_views) : 0.0, 6);
    rep += ",\n " + world_report_json(world, wopt);
    rep += ",\n \"per_frame\": [\n";
    for (std::size_t f = 0; f < n; ++f) {
        const auto& l = track.frames[f];
        rep += f ? ",\n  {\"index\": " : "  {\"index\": ";
        rep += std::to_string(f) + ", \"number\": " + std::to_string(l.number) + ", \"status\": \"" +
               (l.report.status == silo::tracker_status::ok ? "ok" : "skipped") + "\"";
        rep += ", \"hits\": " + std::to_string(l.report.hits) + ", \"candidates\": " + std::to_string(l.report.candidates);
        rep += ", \"examined\": " + std::to_string(l.report.examined) + ", \"full_scan\": " + yes(l.report.full_scan);
        rep += ", \"chosen\": " + std::to_string(l.state) + ", \"zeta\": ";
        append_double(rep, l.zeta, 6);
        rep += ", \"best_zeta\": ";
        append_double(rep, l.report.best_zeta, 6);
        rep += ", \"motion\": ";
        append_double(rep, l.motion, 6);
        rep += ", \"iou\": ";
        append_double(rep, agreement.iou[f], 6);
        rep += std::string(", \"at_border\": ") + yes(agreement.at_border[f] != 0);
        rep += std::string(", \"animated\": ") + yes((world.flags[f] & silo::world_animated) != 0) + ", \"contact\": [" +
               yes((world.contacts[f] & 1) != 0) + ", " + yes((world.contacts[f] & 2) != 0) + "], \"lowest_foot_m\": ";
        append_double(rep, world.lowest[f], 5);
        rep += ", \"box\": [";
        append_double(rep, l.report.frame.centre_x, 6);
        rep += ", ";
        append_double(rep, l.report.frame.centre_y, 6);
        rep += ", ";
        append_double(rep, l.report.frame.height, 6);
        rep += "], \"ms\": ";
        append_double(rep, l.seconds * 1e3, 5);
        rep += "}";
    }
    rep += "\n ]}\n";
    return rep;
}

} // namespace silo::pipeline
