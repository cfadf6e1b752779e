// The pipeline over one clip (silo/pipeline/clip_tracker.hpp): batch and online drivers of the
// core's stages, in the order silo-track has always run them.
#include "silo/pipeline/clip_tracker.hpp"

#include "silo/body/body_model.hpp"
#include "silo/body/points_of_interest.hpp"
#include "silo/pipeline/chain_studies.hpp"
#include "silo/track/frame_tracker.hpp"

#include "silo/io/text_output.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>

namespace silo::pipeline {

namespace {

using clock_type = std::chrono::steady_clock;
constexpr std::size_t d = silo::pose_parameter_count;

double seconds_since(clock_type::time_point t) { return std::chrono::duration<double>(clock_type::now() - t).count(); }

using frame_chain = silo::frame_tracker<128>;

double steady_seconds() noexcept { return std::chrono::duration<double>(clock_type::now().time_since_epoch()).count(); }

std::string number_list(const std::vector<double>& v) {
    std::string r = "[";
    for (std::size_t i = 0; i < v.size(); ++i) {
        if (i) r += ", ";
        silo::io::append_double(r, v[i], 6);
    }
    return r + "]";
}
template <class T> std::string number_list(const std::vector<T>& v) {
    return number_list(std::vector<double>(v.begin(), v.end()));
}

} // namespace

struct clip_tracker::impl {
    const silo::pose_library_view* lib = nullptr;
    clip_options o;
    silo::tracker_options topt;
    silo::body_dimensions dims = silo::standard_body_dimensions();
    int width = 0, height = 0;
    double fps = 30;
    std::size_t window = 0, delay_frames = 0, calibration_window = 0;
    std::size_t bytes = 0, all_bytes = 0;
    std::unique_ptr<std::byte[]> storage;
    std::unique_ptr<clip_chain> trk;
    std::unique_ptr<frame_chain> ft;
    clip_track t; // filled as the clip goes
    std::vector<double> raw;
    silo::online_body_fit online_fit; // the body pass's settings online (frame_tracker copies them)
    std::size_t emitted = 0;
    bool body_seen = false; // the re-fitted held frames taken once the pass calibrated

    bool online() const { return o.online.enabled; }
    bool body_pass() const { return o.body.calibrate || o.body.fit_frames; }

    void emit(std::size_t f, const silo::pose_vector& q) {
        if (o.online.on_final_pose) o.online.on_final_pose(f, q);
        ++emitted;
    }
    // Online: the frames the last push committed, then the lines now final.
    void take_committed() {
        for (std::size_t g = ft->last_committed_first(); g < ft->last_committed_first() + ft->last_committed_count(); ++g) {
            t.path.push_back(ft->state(g));
            raw.resize((g + 1) * d, 0.0);
            if (ft->state(g) == silo::viterbi_skipped) continue; // interpolated at the end, as in batch
            const std::span<const double> q = ft->raw_pose(g);
            std::copy(q.begin(), q.end(), raw.begin() + std::ptrdiff_t(g * d));
            t.frames[g].zeta = ft->zeta(g);
        }
        // The body pass has just calibrated: the frames held meanwhile were chained and fitted again.
        if (!body_seen && o.online.enabled && body_pass() && ft->body_pass().calibrated()) {
            body_seen = true;
            for (std::size_t g = 0; g < t.path.size(); ++g) {
                t.path[g] = ft->state(g);
                if (t.path[g] == silo::viterbi_skipped) continue;
                const std::span<const double> q = ft->raw_pose(g);
                std::copy(q.begin(), q.end(), raw.begin() + std::ptrdiff_t(g * d));
                t.frames[g].zeta = ft->zeta(g);
            }
        }
    }
    silo::body_proportions start_body() const {
        return o.body.model_landmarks ? silo::standard_body_proportions() : silo::mocap_convention_proportions();
    }
    bool finish(clip_track& out, std::string& error);
    bool body_pass_batch(std::vector<float>& zeta, const std::function<void(const silo::body_dimensions&)>& relabel,
                         std::string& error);
    void run_studies();
};

clip_tracker::clip_tracker() : p_(std::make_unique<impl>()) {}
clip_tracker::~clip_tracker() = default;

bool clip_tracker::start(const silo::pose_library_view& lib, int width, int height, std::size_t max_frames, double fps,
                         const clip_options& options, std::string& error) {
    p_ = std::make_unique<impl>();
    impl& s = *p_;
    s.lib = &lib;
    s.o = options;
    s.width = width;
    s.height = height;
    s.fps = fps > 0 ? fps : 30;
    const bool online = s.online();
    silo::tracker_options& topt = s.topt;
    topt = options.chain.tracker;
    if (options.chain.hits) topt.lookup.hits = topt.lookup.min_hits = *options.chain.hits;
    if (options.chain.second_order) topt.second_order = *options.chain.second_order;
    // Batch keeps the whole clip anyway: the faster lookup.  Online: the RAM budget (docs/embedded.md).
    topt.lookup.per_view = options.chain.per_view_lookup ? *options.chain.per_view_lookup : !online;
    // Online there is one pass: the second-order chain (measured: the first-order one swaps legs on side
    // walks, 10.2 against 3.8 px horizontal on the foreign normal walk).
    if (online && !options.chain.second_order && s.body_pass()) topt.second_order = true;
    // ... over 30 hits: measured more accurate than 50 on the foreign clips (horizontally on all five,
    // vertically and in line of sight on four; walk-16_15-normal 3.80 / 5.29 / 4.93 against
    // 3.96 / 5.46 / 5.39 px), the same on six generator bodies, and the
    // tracker's storage at 320 x 240 and 0.5 s falls from 804 KB to 488 KB (the 512 KB budget of
    // docs/embedded.md: the second-order chain's pair states grow with the square of the hits).
    if (online && !options.chain.hits && topt.second_order && s.body_pass()) topt.lookup.hits = topt.lookup.min_hits = 30;
    s.delay_frames = std::size_t(std::lround(options.online.delay_seconds * s.fps));
    s.calibration_window = std::max<std::size_t>(12, std::size_t(std::lround(options.body.calibration_seconds * s.fps)));
    s.window = online ? s.delay_frames + 1 : max_frames;
    // Batch: the tracker over the whole clip.  Online: frame_tracker (the tracker with a window of
    // delay + 1 frames, commits, smoothing), fed the masks given here.  Its pose ring reaches over
    // frame_tracker's default gap (64 frames): a longer gap is handed out held, not waited for.
    silo::frame_tracker_options ftopt;
    ftopt.track = topt;
    ftopt.delay_frames = s.delay_frames;
    ftopt.smooth = options.smooth.enabled;
    ftopt.spline = options.smooth.spline;
    ftopt.segment = false;
    ftopt.relabel = options.labels.relabel;
    ftopt.labels = options.labels.limbs;
    ftopt.label_lag = options.labels.lag;
    // The body pass inside frame_tracker (silo/track/online_body_pass.hpp), with this pipeline's
    // settings: the start body and prior of the landmark convention, the fits' options.
    if (online && s.body_pass()) {
        silo::online_body_options& bo = ftopt.body;
        bo.calibrate = options.body.calibrate;
        bo.fit_frames = options.body.fit_frames;
        bo.calibration_window = s.calibration_window;
        bo.calibrations = options.body.online_calibrations;
        bo.rechain = options.body.online_rechain;
        bo.calibration_frames = options.body.fit.calibration_frames;
        bo.second_pass_hits = options.body.second_pass_hits;
        bo.placed_hits = options.body.placed_hits;
        s.online_fit.start = options.body.start_body ? *options.body.start_body : s.start_body();
        s.online_fit.calibration = options.body.fit.calibration;
        s.online_fit.calibration.fit.body_prior = silo::body_proportion_ranges(s.start_body());
        s.online_fit.frame_fit = options.body.fit.frame_fit;
        bo.fit = &s.online_fit;
        bo.clock = steady_seconds;
    } else {
        ftopt.body.calibrate = ftopt.body.fit_frames = false;
    }
    const std::size_t views = lib.views().size();
    s.bytes = online ? frame_chain::tracker_storage(width, height, views, ftopt)
                     : clip_chain::storage_bytes(width, height, views, s.window, topt);
    s.all_bytes = online ? frame_chain::storage_bytes(width, height, views, ftopt) : s.bytes;
    s.storage.reset(new std::byte[s.all_bytes]);
    if (online) {
        s.ft = std::make_unique<frame_chain>();
        if (const auto st = s.ft->init(lib, s.dims, width, height, {s.storage.get(), s.all_bytes}, ftopt);
            st != silo::frame_tracker_status::ok) {
            error = std::string("cannot start the tracker: ") + silo::to_string(st);
            return false;
        }
    } else {
        s.trk = std::make_unique<clip_chain>();
        if (const auto st = s.trk->init(lib, s.dims, width, height, s.window, {s.storage.get(), s.bytes}, topt);
            st != silo::tracker_status::ok) {
            error = std::string("cannot start the tracker: ") + silo::to_string(st);
            return false;
        }
    }
    s.t.width = width;
    s.t.height = height;
    s.t.fps = s.fps;
    s.t.masks.reset(width, height);
    return true;
}

bool clip_tracker::push(silo::mask_view mask, std::int64_t number, std::string file, silo::tracker_frame_report& report,
                        std::string& /*error: none can happen once started*/) {
    impl& s = *p_;
    const auto t0 = clock_type::now();
    s.t.masks.add(mask);
    s.t.frames.emplace_back();
    clip_frame& fr = s.t.frames.back();
    fr.number = number;
    fr.file = std::move(file);
    fr.report = s.online() ? s.ft->push_mask(mask) : s.trk->push(mask);
    report = fr.report;
    if (s.online()) s.take_committed();
    fr.seconds = seconds_since(t0);
    s.t.seconds.track += fr.seconds;
    if (report.status == silo::tracker_status::skipped) ++s.t.skipped;
    if (s.online() && (report.status == silo::tracker_status::ok || report.status == silo::tracker_status::skipped)) {
        silo::committed_pose final_pose;
        while (s.ft->next_pose(final_pose)) s.emit(final_pose.frame, final_pose.pose);
    }
    return true;
}

bool clip_tracker::finish(clip_track& out, std::string& error) { return p_->finish(out, error); }

std::size_t clip_tracker::capacity() const { return p_->window; }
const clip_chain& clip_tracker::chain() const { return p_->online() ? p_->ft->tracker_core() : *p_->trk; }
const silo::tracker_options& clip_tracker::chain_options() const { return p_->topt; }
std::size_t clip_tracker::tracker_storage_bytes() const { return p_->bytes; }
std::size_t clip_tracker::frame_tracker_storage_bytes() const { return p_->all_bytes; }

void clip_tracker::impl::run_studies() {
    const std::size_t n = t.frames.size();
    chain_tables tables;
    tables.lambda = topt.lambda;
    tables.jump_pairs = topt.kinetic_jumps;
    tables.weights = silo::standard_motion_weights(dims.stature);
    tables.unary.resize(n);
    tables.states.resize(n);
    tables.boxes.resize(n);
    for (std::size_t f = 0; f < n; ++f) {
        tables.boxes[f] = t.frames[f].report.frame;
        if (t.frames[f].report.status != silo::tracker_status::ok) continue;
        for (std::uint32_t c = 0; c < t.frames[f].report.candidates; ++c) {
            tables.unary[f].push_back(trk->candidate(f, std::int32_t(c)).zeta);
            silo::part_motion_state st;
            silo::compute_motion_state(dims, trk->pose(f, std::int32_t(c)), st, tables.weights);
            tables.states[f].push_back(st);
        }
    }
    compute_transitions(tables);
    const study_stage_options& so = o.studies;
    if (so.convergence_runs > 0) {
        const auto c = study_convergence(tables, *lib, dims, std::size_t(so.convergence_runs), std::uint64_t(so.seed));
        t.study_convergence_json = "{\"study\": \"convergence (paper Fig. 13)\", \"chain\": \"first order\", \"runs\": " +
                                   std::to_string(c.runs) + ", \"seed\": " + std::to_string(so.seed) +
                                   ",\n \"distinct_per_frame\": " + number_list(c.distinct) +
                                   ",\n \"distinct_solutions_per_frame\": " + number_list(c.distinct_paths) +
                                   ",\n \"agree_with_free_chain_per_frame\": " + number_list(c.agree) + "}\n";
    }
    if (so.prefixes) {
        const auto p = study_prefixes(tables);
        t.study_prefixes_json = "{\"study\": \"end effects (paper Fig. 14)\", \"chain\": \"first order\",\n \"length\": " +
                                number_list(p.length) + ",\n \"changed_frames\": " + number_list(p.changed) +
                                ",\n \"reach\": " + number_list(p.reach) + "}\n";
    }
}

// The body pass (docs/tracking-foreign.md): calibrate the performer's body on the frames the chain
// matched best; chain again with every hit laid onto its mask with that body (the first pass's
// hits, a second-order chain over the best second_pass_hits of them); calibrate again on that
// chain; then lay every frame's pose onto its mask (silhouette_fit).
bool clip_tracker::impl::body_pass_batch(std::vector<float>& zeta,
                                         const std::function<void(const silo::body_dimensions&)>& relabel,
                                         std::string& error) {
    const std::size_t n = t.frames.size();
    std::vector<std::int32_t>& path = t.path;
    fit_track_options& fopt = o.body.fit;
    auto mask_of = [&](std::size_t f) { return t.masks[f]; };
    silo::body_proportions bp = o.body.start_body ? *o.body.start_body : start_body();
    fit_track_report& fit_rep = t.fit;
    auto calibrate_on_chain = [&]() {
        fopt.calibrate = true;
        fopt.fit_frames = false;
        fit_track_report r;
        const bool ok = fit_track(raw, path, zeta, width, height, mask_of, fopt, bp, r);
        fit_rep.calibration = r.calibration;
        fit_rep.calibration_frames = r.calibration_frames;
        fit_rep.calibration_frame_list = r.calibration_frame_list;
        fit_rep.seconds_calibration += r.seconds_calibration;
        t.body = silo::make_body_dimensions(bp);
        return ok;
    };
    if (o.body.calibrate && !calibrate_on_chain()) {
        error = "internal error: the calibration failed";
        return false;
    }
    if (t.second_pass) {
        const auto t1 = clock_type::now();
        silo::tracker_options topt2 = topt;
        topt2.second_order = true;
        auto trk2 = std::make_unique<clip_chain>();
        const std::size_t bytes2 = clip_chain::storage_bytes(width, height, lib->views().size(), window, topt2);
        std::unique_ptr<std::byte[]> storage2(new std::byte[bytes2]);
        if (trk2->init(*lib, dims, width, height, window, {storage2.get(), bytes2}, topt2) != silo::tracker_status::ok) {
            error = "internal error: cannot start the second pass";
            return false;
        }
        trk2->use_body(t.body, silo::body_shape::normal, {}, o.body.second_pass_hits, o.body.placed_hits);
        // The hits are the first pass's (the lookup does not depend on the body): only the
        // observation is made again, and every hit is laid onto it with the body.
        std::vector<std::byte> ows(silo::observe_workspace_bytes(width, height));
        auto obs = std::make_unique<silo::observed_silhouette>();
        std::vector<silo::lookup_hit> hits;
        for (std::size_t f = 0; f < n; ++f) {
            hits.clear();
            const std::uint32_t nc = t.frames[f].report.candidates;
            for (std::uint32_t c = 0; c < nc; ++c) {
                const silo::track_candidate& tc = trk->candidate(f, std::int32_t(c));
                if (tc.jump) continue;
                silo::lookup_hit h;
                h.view = tc.view;
                h.chamfer = tc.chamfer; // the second pass ranks them again by the library view's zeta
                hits.push_back(h);
            }
            const silo::describe_status ds = nc ? silo::observe_silhouette(mask_of(f), ows, *obs) : silo::describe_status::empty;
            trk2->push_looked_up(ds, *obs, hits, t.frames[f].report.examined);
        }
        if (trk2->decode(path) != n) {
            error = "internal error: decoding the second chain failed";
            return false;
        }
        raw.assign(n * d, 0.0);
        for (std::size_t f = 0; f < n; ++f) {
            if (path[f] == silo::viterbi_skipped) continue;
            const silo::pose_vector q = trk2->pose(f, path[f]);
            for (std::size_t j = 0; j < d; ++j) raw[f * d + j] = q[int(j)];
            t.frames[f].zeta = trk2->candidate(f, path[f]).zeta;
            zeta[f] = float(t.frames[f].zeta);
        }
        silo::fill_skipped_poses(path, raw);
        relabel(t.body);
        trk = std::move(trk2);
        storage = std::move(storage2);
        t.seconds.second_pass = seconds_since(t1);
        if (!calibrate_on_chain()) {
            error = "internal error: the calibration failed";
            return false;
        }
    }
    if (o.body.fit_frames) {
        fopt.calibrate = false;
        fopt.fit_frames = true;
        fopt.replace = !t.second_pass; // a body changed since the chain: start from its box placement
        fit_track_report r;
        if (!fit_track(raw, path, zeta, width, height, mask_of, fopt, bp, r)) {
            error = "internal error: the fit failed";
            return false;
        }
        fit_rep.zeta_before = r.zeta_before;
        fit_rep.zeta_after = r.zeta_after;
        fit_rep.fitted_frames = r.fitted_frames;
        fit_rep.seconds_frames = r.seconds_frames;
    }
    return true;
}

bool clip_tracker::impl::finish(clip_track& out, std::string& error) {
    const std::size_t n = t.frames.size();
    std::vector<std::int32_t>& path = t.path;
    // Chain, then poses.
    auto t0 = clock_type::now();
    if (online()) {
        ft->finish();
        take_committed();
        if (path.size() != n) {
            error = "internal error: decoding the chain failed";
            return false;
        }
    } else {
        path.resize(n);
        if (trk->decode(path) != n) {
            error = "internal error: decoding the chain failed";
            return false;
        }
    }
    if (o.oracle) {
        for (std::size_t f = 0; f < n; ++f) {
            const auto it = o.oracle->frames.find(long(f));
            if (path[f] == silo::viterbi_skipped || it == o.oracle->frames.end() || it->second.size() != silo::point_count) continue;
            double best = 1e300;
            for (std::uint32_t c = 0; c < t.frames[f].report.candidates; ++c) {
                const silo::pose_vector q = trk->pose(f, std::int32_t(c));
                silo::body_pose_frames fk;
                silo::forward_kinematics(dims, q, fk);
                const double s = q[silo::index(silo::pose_parameter::image_scale)];
                double e = 0;
                for (std::size_t k = 0; k < silo::point_count; ++k) {
                    const double dx = q[silo::index(silo::pose_parameter::image_tx)] + s * fk.points[k].x() - it->second[k][0];
                    const double dy = q[silo::index(silo::pose_parameter::image_ty)] - s * fk.points[k].y() - it->second[k][1];
                    e += dx * dx + dy * dy;
                }
                if (e < best) {
                    best = e;
                    path[f] = std::int32_t(c);
                }
            }
        }
    }
    if (!online()) {
        raw.assign(n * d, 0.0);
        for (std::size_t f = 0; f < n; ++f) {
            if (path[f] == silo::viterbi_skipped) continue;
            const silo::pose_vector q = trk->pose(f, path[f]);
            for (std::size_t j = 0; j < d; ++j) raw[f * d + j] = q[int(j)];
            t.frames[f].zeta = trk->candidate(f, path[f]).zeta;
        }
    }
    // Research studies of the chain (batch: every frame's candidates are still in the tracker).
    if (!online() && (o.studies.convergence_runs > 0 || o.studies.prefixes)) run_studies();
    const silo::motion_weights mw = silo::standard_motion_weights(dims.stature);
    silo::part_motion_state prev_state{}, state{};
    bool have_prev = false;
    for (std::size_t f = 0; f < n; ++f) {
        t.frames[f].state = path[f];
        if (path[f] == silo::viterbi_skipped) continue;
        silo::pose_vector q;
        for (std::size_t j = 0; j < d; ++j) q[int(j)] = raw[f * d + j];
        silo::compute_motion_state(dims, q, state);
        t.frames[f].motion = have_prev ? silo::motion_difference(prev_state, state, mw) : 0.0;
        prev_state = state;
        have_prev = true;
    }
    silo::fill_skipped_poses(path, raw);
    // One left and one right through the clip (limb_labels.hpp): the legs and arms of every
    // tracked frame relabelled (smoothness; strides that alternate), on the final chain's poses.
    const bool relabel_batch = o.labels.relabel && !online() && !o.oracle; // the oracle's labels are the truth's
    auto relabel_raw = [&](const silo::body_dimensions& bd) {
        if (!relabel_batch) return;
        std::unique_ptr<bool[]> tracked(new bool[n]);
        for (std::size_t f = 0; f < n; ++f) tracked[f] = path[f] != silo::viterbi_skipped;
        t.labels = silo::relabel_limbs(bd, raw, n, std::span<const bool>(tracked.get(), n), o.labels.limbs, o.labels.lag);
        silo::fill_skipped_poses(path, raw);
    };
    if (!(o.body.calibrate && o.body.second_pass_hits > 0)) relabel_raw(dims);
    t.seconds.chain = seconds_since(t0);
    // The performer's body, and every pose laid onto its mask with it.  The start and the prior:
    // where capture skeletons put their joints (the default), or the standard figure's own template
    // (model_landmarks: the convention of silo-render's truth).
    t0 = clock_type::now();
    o.body.fit.calibration.fit.body_prior = silo::body_proportion_ranges(start_body());
    t.body = (body_pass() || o.body.start_body) ? silo::make_body_dimensions(o.body.start_body ? *o.body.start_body : start_body())
                                                : dims;
    if (online() && body_pass()) {
        const silo::online_body_pass& pass = ft->body_pass();
        t.body = pass.dimensions();
        t.fit.calibration = pass.calibration_report();
        t.fit.calibration_frames = pass.calibration_frames_used();
        t.fit.seconds_calibration = pass.calibration_seconds();
        t.fit.seconds_frames = pass.fit_seconds();
    }
    t.second_pass = o.body.calibrate && o.body.second_pass_hits > 0 && !online();
    t.second_pass_hits = t.second_pass ? o.body.second_pass_hits : 0;
    if (body_pass() && !online()) {
        std::vector<float> zeta(n, 0.0f);
        for (std::size_t f = 0; f < n; ++f) zeta[f] = float(t.frames[f].zeta);
        if (!body_pass_batch(zeta, relabel_raw, error)) return false;
    }
    t.seconds.fit = seconds_since(t0);
    t0 = clock_type::now();
    t.smoothed.assign(n * d, 0.0);
    if (o.smooth.enabled) {
        std::vector<double> coeffs(silo::spline_coefficient_count(n, d, o.smooth.spline));
        if (silo::smooth_poses(raw, n, coeffs, t.smoothed, o.smooth.spline) != silo::spline_status::ok) {
            error = "internal error: smoothing failed";
            return false;
        }
    } else {
        t.smoothed = raw;
    }
    t.seconds.smooth = seconds_since(t0);
    t0 = clock_type::now();
    if (o.refine.enabled) {
        auto mask_of = [&](std::size_t f) -> silo::mask_view {
            if (path[f] == silo::viterbi_skipped) return {};
            return t.masks[f];
        };
        t.smoothed = raw;
        if (!refine_track(t.body, t.smoothed, n, width, height, mask_of, o.refine.refine, o.smooth.spline, t.refinement)) {
            error = "internal error: refinement failed";
            return false;
        }
    }
    t.seconds.refine = seconds_since(t0);
    t.poses.assign(n, silo::pose_vector{});
    for (std::size_t f = 0; f < n; ++f)
        for (std::size_t j = 0; j < d; ++j) t.poses[f][int(j)] = t.smoothed[f * d + j];
    t.lines_while_streaming = emitted;
    if (online())
        for (silo::committed_pose final_pose; ft->next_pose(final_pose);) emit(final_pose.frame, final_pose.pose); // the rest, as frame_tracker ends the stream
    if (online()) {
        t.labels.swapped_legs = ft->exchanged_legs();
        t.labels.swapped_arms = ft->exchanged_arms();
    }
    t.relabelled = o.labels.relabel && (online() || !o.oracle);
    t.chain = topt;
    t.delay_frames = online() ? delay_frames : 0;
    t.tracker_storage_bytes = bytes;
    t.frame_tracker_storage_bytes = online() ? all_bytes : 0;
    out = std::move(t);
    t = clip_track{};
    return true;
}

} // namespace silo::pipeline
