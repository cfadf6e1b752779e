// Building .silo libraries from motion capture (see silo/io/library_builder.hpp).
#include "silo/io/library_builder.hpp"

#include "silo/body/body_model.hpp"
#include "silo/body/body_shapes.hpp"
#include "silo/body/ortho_camera.hpp"
#include "silo/body/render_silhouette.hpp"
#include "silo/io/mocap_file.hpp"
#include "silo/io/mocap_landmarks.hpp"
#include "silo/io/motion_retarget.hpp"
#include "silo/io/silo_file_writer.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <numeric>
#include <thread>

namespace silo::io {
namespace {

using clock_type = std::chrono::steady_clock;

double seconds_since(clock_type::time_point t0) {
    return std::chrono::duration<double>(clock_type::now() - t0).count();
}

int canvas_size(const library_build_options& o) { return static_cast<int>(std::ceil(1.6 * o.render_height_px)) | 1; }

// The 20 points of a pose with its yaw removed, pelvis at the origin (metres).
void pose_points(const silo::body_dimensions& d, silo::pose_vector q, std::array<Eigen::Vector3d, silo::point_count>& out) {
    q[static_cast<int>(silo::index(silo::pose_parameter::torso_yaw))] = 0.0;
    silo::body_pose_frames f;
    silo::forward_kinematics(d, q, f);
    out = f.points;
}

std::string json_escape(const std::string& s) {
    std::string o;
    for (char c : s) {
        if (c == '"' || c == '\\') o += '\\';
        if (static_cast<unsigned char>(c) < 0x20) continue;
        o += c;
    }
    return o;
}

// Read a mocap file and retarget every frame onto `dims`.
bool retarget_file(const std::string& file, const library_build_options& o, const silo::body_dimensions& dims,
                   motion& m, std::vector<silo::pose_vector>& poses, std::string& error) {
    mocap_file_options mo;
    mo.asf_path = o.asf_path;
    if (const parse_result r = read_mocap_file(file, m, mo); !r) {
        error = r.description();
        return false;
    }
    mocap_landmark_map map;
    std::string why;
    if (!map_landmarks(m, map, why)) {
        error = why; // names the file already
        return false;
    }
    std::vector<silo::landmark_set> frames;
    motion_landmarks(m, map, frames);
    retarget_frames(dims, frames, poses);
    return true;
}

} // namespace

bool describe_library_view(const silo::pose_vector& pose, const silo::view_direction& dir, const library_build_options& o,
                           silo::silhouette_descriptor& out, bool* clipped) {
    // Per-thread scratch: the tool builds many views, a test a few.
    thread_local std::vector<std::uint8_t> mask;
    thread_local std::vector<std::byte> ws;
    const int n = canvas_size(o);
    mask.assign(static_cast<std::size_t>(n) * n, 0);
    if (ws.size() < silo::describe_workspace_bytes(n, n)) ws.resize(silo::describe_workspace_bytes(n, n));
    const silo::body_dimensions d = silo::standard_body_dimensions();
    silo::body_pose_frames f;
    silo::forward_kinematics(d, pose, f);
    std::array<silo::part_shape, silo::body_part_count> shapes;
    silo::body_part_shapes(d, f, shapes, o.shape);
    const double scale = o.render_height_px / d.stature;
    const double c = 0.5 * n;
    const silo::ortho_camera cam{dir.azimuth, dir.elevation, scale, c, c};
    silo::render_silhouette(shapes, cam, {mask.data(), n, n});
    if (clipped) {
        bool touch = false;
        for (int i = 0; i < n && !touch; ++i)
            touch = mask[static_cast<std::size_t>(i)] || mask[static_cast<std::size_t>(n - 1) * n + i] ||
                    mask[static_cast<std::size_t>(i) * n] || mask[static_cast<std::size_t>(i) * n + n - 1];
        *clipped = touch;
    }
    silo::silhouette_frame fr;
    if (silo::describe_silhouette(silo::mask_view(mask.data(), n, n), ws, out, fr) != silo::describe_status::ok) return false;
    // Box centre relative to the pelvis (the image centre), and height, in model millimetres.
    const double mm = 1000.0 / scale;
    out.centre_x = static_cast<std::int16_t>(std::lround((fr.centre_x - c) * mm));
    out.centre_y = static_cast<std::int16_t>(std::lround((fr.centre_y - c) * mm));
    out.height = static_cast<std::uint16_t>(std::lround(fr.height * mm));
    return true;
}

void pose_neighbour_feature(const silo::pose_record& pose, float out[60]) {
    silo::pose_vector q;
    for (std::size_t i = 0; i < silo::library_parameter_count; ++i) q[static_cast<int>(i)] = pose.parameters[i];
    std::array<Eigen::Vector3d, silo::point_count> pts;
    pose_points(silo::standard_body_dimensions(), q, pts);
    const double s = 1.0 / std::sqrt(static_cast<double>(silo::point_count));
    for (std::size_t i = 0; i < silo::point_count; ++i)
        for (int c = 0; c < 3; ++c) out[i * 3 + std::size_t(c)] = static_cast<float>(pts[i][c] * s);
}

void find_pose_neighbours(const std::vector<float>& points, std::size_t n, std::size_t dims, std::uint32_t k, double radius,
                          unsigned threads, std::vector<std::uint32_t>& rows, std::uint64_t* comparisons) {
    const std::size_t w = 1 + std::size_t(k);
    rows.assign(n * w, silo::pose_neighbour_unused);
    if (comparisons) *comparisons = 0;
    if (n == 0 || k == 0) {
        for (std::size_t p = 0; p < n; ++p) rows[p * w] = 0;
        return;
    }
    // Principal axes: distances are unchanged by the rotation, and most of the spread lands in the
    // first coordinates, so (a) sorting by the first one bounds the sweep and (b) a partial sum over
    // the leading coordinates passes the bound early for far poses.
    Eigen::VectorXd mean = Eigen::VectorXd::Zero(Eigen::Index(dims));
    for (std::size_t p = 0; p < n; ++p)
        for (std::size_t d = 0; d < dims; ++d) mean[Eigen::Index(d)] += points[p * dims + d];
    mean /= double(n);
    Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(Eigen::Index(dims), Eigen::Index(dims));
    Eigen::VectorXd x(static_cast<Eigen::Index>(dims));
    for (std::size_t p = 0; p < n; ++p) {
        for (std::size_t d = 0; d < dims; ++d) x[Eigen::Index(d)] = points[p * dims + d] - mean[Eigen::Index(d)];
        cov.selfadjointView<Eigen::Lower>().rankUpdate(x);
    }
    cov = cov.selfadjointView<Eigen::Lower>();
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(cov);
    const Eigen::MatrixXd axes = es.eigenvectors().rowwise().reverse(); // largest variance first
    std::vector<float> rot(n * dims);
    for (std::size_t p = 0; p < n; ++p) {
        for (std::size_t d = 0; d < dims; ++d) x[Eigen::Index(d)] = points[p * dims + d] - mean[Eigen::Index(d)];
        const Eigen::VectorXd y = axes.transpose() * x;
        for (std::size_t d = 0; d < dims; ++d) rot[p * dims + d] = static_cast<float>(y[Eigen::Index(d)]);
    }
    std::vector<std::uint32_t> order(n);
    std::iota(order.begin(), order.end(), 0u);
    std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return rot[a * dims] < rot[b * dims]; });
    std::vector<float> sorted(n * dims); // rows in sweep order, so the sweep reads memory in order
    for (std::size_t i = 0; i < n; ++i) std::copy_n(rot.begin() + std::ptrdiff_t(order[i] * dims), dims, sorted.begin() + std::ptrdiff_t(i * dims));

    const double r2 = radius * radius;
    std::atomic<std::size_t> next{0};
    std::atomic<std::uint64_t> compared{0};
    constexpr std::size_t block = 64;
    auto worker = [&]() {
        struct best { double d2; std::uint32_t pose; };
        std::vector<best> heap; // max-heap of the k nearest so far (front = farthest kept)
        const auto farther = [](const best& a, const best& b) { return a.d2 < b.d2 || (a.d2 == b.d2 && a.pose < b.pose); };
        std::uint64_t local = 0;
        for (std::size_t b0; (b0 = next.fetch_add(block)) < n;) {
            for (std::size_t i = b0; i < std::min(n, b0 + block); ++i) {
                heap.clear();
                const float* a = sorted.data() + i * dims;
                double bound = r2; // squared: a candidate must be within it
                auto consider = [&](std::size_t j) {
                    const float* b = sorted.data() + j * dims;
                    double s = 0;
                    for (std::size_t d = 0; d < dims && s <= bound; ++d) {
                        const double e = double(a[d]) - double(b[d]);
                        s += e * e;
                    }
                    ++local;
                    if (s > bound) return;
                    const best c{s, order[j]};
                    if (heap.size() == k) {
                        if (!farther(c, heap.front())) return;
                        std::pop_heap(heap.begin(), heap.end(), farther);
                        heap.back() = c;
                    } else {
                        heap.push_back(c);
                    }
                    std::push_heap(heap.begin(), heap.end(), farther);
                    if (heap.size() == k) bound = std::min(bound, heap.front().d2);
                };
                // Sweep both ways until the first coordinate alone is past the bound.
                for (std::size_t j = i + 1; j < n; ++j) {
                    const double e = double(sorted[j * dims]) - double(a[0]);
                    if (e * e > bound) break;
                    consider(j);
                }
                for (std::size_t j = i; j-- > 0;) {
                    const double e = double(a[0]) - double(sorted[j * dims]);
                    if (e * e > bound) break;
                    consider(j);
                }
                std::sort_heap(heap.begin(), heap.end(), farther);
                std::uint32_t* row = rows.data() + std::size_t(order[i]) * w;
                row[0] = static_cast<std::uint32_t>(heap.size());
                for (std::size_t m = 0; m < heap.size(); ++m) row[1 + m] = heap[m].pose;
            }
        }
        compared += local;
    };
    const unsigned nthreads = threads ? threads : std::max(1u, std::thread::hardware_concurrency());
    std::vector<std::thread> pool;
    for (unsigned t = 1; t < nthreads; ++t) pool.emplace_back(worker);
    worker();
    for (auto& th : pool) th.join();
    if (comparisons) *comparisons = compared.load();
}

void build_pose_neighbours(built_library& lib, const library_build_options& o) {
    lib.neighbour_rows.clear();
    lib.neighbour_header = silo::pose_neighbour_header{};
    if (o.neighbours == 0) return;
    const auto t0 = clock_type::now();
    const std::uint32_t k = std::min<std::uint32_t>(o.neighbours, silo::pose_neighbours_capacity);
    constexpr std::size_t dims = 3 * silo::point_count;
    const std::size_t n = lib.poses.size();
    std::vector<float> feats(n * dims);
    for (std::size_t p = 0; p < n; ++p) pose_neighbour_feature(lib.poses[p], feats.data() + p * dims);
    find_pose_neighbours(feats, n, dims, k, o.neighbour_threshold_m, o.threads, lib.neighbour_rows);
    lib.neighbour_header.max_neighbours = k;
    lib.neighbour_header.pose_count = static_cast<std::uint32_t>(n);
    lib.neighbour_header.threshold_m = static_cast<float>(o.neighbour_threshold_m);
    lib.seconds_neighbours = seconds_since(t0);
}

bool build_library(const std::vector<std::string>& mocap_files, const library_build_options& o, built_library& out,
                   std::string& error) {
    out = built_library{};
    if (o.azimuth_count < 1 || o.azimuth_count > 3600 || o.elevations_deg.empty() || !(o.render_height_px >= 16) ||
        !(o.render_height_px <= 2048) || !(o.prune_threshold_m >= 0)) {
        error = "invalid library options (azimuths 1..3600, at least one elevation, height 16..2048 px, threshold >= 0)";
        return false;
    }
    const silo::body_dimensions dims = silo::standard_body_dimensions();

    // 1. Read and retarget every trial.
    auto t0 = clock_type::now();
    struct trial_poses {
        std::vector<silo::pose_vector> poses;
    };
    std::vector<trial_poses> trials;
    for (std::size_t t = 0; t < mocap_files.size(); ++t) {
        const std::string& file = mocap_files[t];
        if (o.progress) o.progress("reading", t, mocap_files.size());
        motion m;
        trial_poses tp;
        if (!retarget_file(file, o, dims, m, tp.poses, error)) return false;
        library_trial_stats st;
        st.file = file;
        st.frames = m.frame_count;
        out.trials.push_back(st);
        trials.push_back(std::move(tp));
    }
    out.seconds_reading = seconds_since(t0);

    // 2. Prune: greedy, in trial and time order.
    t0 = clock_type::now();
    std::vector<std::array<Eigen::Vector3d, silo::point_count>> kept_points;
    const double thr = o.prune_threshold_m;
    std::size_t total_frames = 0, done_frames = 0;
    for (const auto& tp : trials) total_frames += tp.poses.size();
    for (std::size_t t = 0; t < trials.size(); ++t) {
        for (std::size_t f = 0; f < trials[t].poses.size(); ++f, ++done_frames) {
            if (o.progress && done_frames % 256 == 0) o.progress("pruning", done_frames, total_frames);
            std::array<Eigen::Vector3d, silo::point_count> pts;
            pose_points(dims, trials[t].poses[f], pts);
            bool redundant = false;
            for (const auto& k : kept_points) {
                bool all_close = true;
                for (std::size_t i = 0; i < silo::point_count && all_close; ++i)
                    all_close = (k[i] - pts[i]).squaredNorm() <= thr * thr;
                if (all_close) {
                    redundant = true;
                    break;
                }
            }
            if (redundant) continue;
            kept_points.push_back(pts);
            silo::pose_record rec{};
            silo::pose_vector q = trials[t].poses[f];
            q[static_cast<int>(silo::index(silo::pose_parameter::torso_yaw))] = 0.0;
            for (std::size_t i = 0; i < silo::library_parameter_count; ++i) rec.parameters[i] = static_cast<float>(q[static_cast<int>(i)]);
            // No image mapping in the library: the match supplies it.
            rec.parameters[silo::index(silo::pose_parameter::image_tx)] = 0.0f;
            rec.parameters[silo::index(silo::pose_parameter::image_ty)] = 0.0f;
            rec.parameters[silo::index(silo::pose_parameter::image_scale)] = 1.0f;
            rec.trial = static_cast<std::uint32_t>(t);
            rec.frame = static_cast<std::uint32_t>(f);
            out.poses.push_back(rec);
            ++out.trials[t].poses_kept;
        }
    }
    out.seconds_pruning = seconds_since(t0);

    // 3. Render and describe every view, in parallel.
    t0 = clock_type::now();
    for (double e : o.elevations_deg)
        for (int a = 0; a < o.azimuth_count; ++a)
            out.directions.push_back({static_cast<float>(2.0 * std::numbers::pi * a / o.azimuth_count),
                                      static_cast<float>(e * std::numbers::pi / 180.0)});
    const std::size_t vpp = out.directions.size();
    out.views.resize(out.poses.size() * vpp);
    std::atomic<std::size_t> next{0}, done{0}, clipped{0}, empty{0};
    const unsigned nthreads = o.threads ? o.threads : std::max(1u, std::thread::hardware_concurrency());
    out.threads_used = nthreads;
    auto render_pose = [&](std::size_t p) {
        silo::pose_vector q;
        for (std::size_t i = 0; i < silo::library_parameter_count; ++i) q[static_cast<int>(i)] = out.poses[p].parameters[i];
        for (std::size_t v = 0; v < vpp; ++v) {
            bool clip = false;
            silo::silhouette_descriptor& d = out.views[p * vpp + v];
            if (!describe_library_view(q, out.directions[v], o, d, &clip)) {
                d = silo::silhouette_descriptor{};
                ++empty;
            }
            if (clip) ++clipped;
        }
        ++done;
    };
    auto worker = [&]() {
        for (std::size_t p; (p = next.fetch_add(1)) < out.poses.size();) render_pose(p);
    };
    std::vector<std::thread> pool;
    for (unsigned i = 1; i < nthreads; ++i) pool.emplace_back(worker);
    // The calling thread works too, and reports progress between its poses.
    for (std::size_t p; (p = next.fetch_add(1)) < out.poses.size();) {
        render_pose(p);
        if (o.progress) o.progress("rendering", done.load(), out.poses.size());
    }
    for (auto& th : pool) th.join();
    if (o.progress) o.progress("rendering", out.poses.size(), out.poses.size());
    out.clipped_views = clipped;
    out.empty_views = empty;
    out.seconds_rendering = seconds_since(t0);

    silo::library_header& h = out.header;
    h.pose_count = static_cast<std::uint32_t>(out.poses.size());
    h.views_per_pose = static_cast<std::uint32_t>(vpp);
    h.view_count = static_cast<std::uint32_t>(out.views.size());
    h.trial_count = static_cast<std::uint32_t>(out.trials.size());
    h.render_height_px = static_cast<float>(o.render_height_px);
    h.prune_threshold_m = static_cast<float>(o.prune_threshold_m);
    h.shape = static_cast<std::uint32_t>(o.shape);
    build_pose_neighbours(out, o);
    return true;
}

bool measure_frame_motion(const std::vector<std::string>& mocap_files, const library_build_options& o,
                          std::vector<frame_motion_stats>& out, std::string& error) {
    out.clear();
    const silo::body_dimensions dims = silo::standard_body_dimensions();
    for (const std::string& file : mocap_files) {
        motion m;
        std::vector<silo::pose_vector> poses;
        if (!retarget_file(file, o, dims, m, poses, error)) return false;
        std::vector<double> d;
        std::array<Eigen::Vector3d, silo::point_count> prev{}, cur{};
        for (std::size_t f = 0; f < poses.size(); ++f) {
            pose_points(dims, poses[f], cur);
            if (f) {
                double mx = 0;
                for (std::size_t i = 0; i < silo::point_count; ++i) mx = std::max(mx, (cur[i] - prev[i]).norm());
                d.push_back(mx);
            }
            prev = cur;
        }
        frame_motion_stats st;
        st.file = file;
        st.fps = m.frame_time > 0 ? 1.0 / m.frame_time : 0;
        st.pairs = d.size();
        if (!d.empty()) {
            std::sort(d.begin(), d.end());
            st.median_m = d[d.size() / 2];
            st.p90_m = d[std::min(d.size() - 1, d.size() * 9 / 10)];
            st.max_m = d.back();
        }
        out.push_back(st);
    }
    return true;
}

std::vector<unsigned char> serialize_library(const built_library& lib, const library_build_options& o) {
    std::string meta = "{\"generator\": \"silo-pack\", \"format\": \"silo library 1.0\",\n \"prune_threshold_m\": ";
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.6g", o.prune_threshold_m);
    meta += buf;
    meta += ", \"neighbours\": " + std::to_string(lib.neighbour_header.max_neighbours);
    std::snprintf(buf, sizeof buf, "%.6g", double(lib.neighbour_header.threshold_m));
    meta += ", \"neighbour_threshold_m\": ";
    meta += buf;
    meta += ", \"azimuth_count\": " + std::to_string(o.azimuth_count) + ", \"elevations_deg\": [";
    for (std::size_t i = 0; i < o.elevations_deg.size(); ++i) {
        std::snprintf(buf, sizeof buf, "%s%.6g", i ? ", " : "", o.elevations_deg[i]);
        meta += buf;
    }
    std::snprintf(buf, sizeof buf, "%.6g", o.render_height_px);
    meta += "], \"build_seconds\": {";
    char times[256];
    std::snprintf(times, sizeof times, "\"reading\": %.3f, \"pruning\": %.3f, \"rendering\": %.3f, \"neighbours\": %.3f, \"threads\": %u}",
                  lib.seconds_reading, lib.seconds_pruning, lib.seconds_rendering, lib.seconds_neighbours, lib.threads_used);
    meta += times;
    meta += ", \"render_height_px\": ";
    meta += buf;
    meta += ", \"shape\": \"" + std::string(silo::to_string(o.shape)) + "\",\n \"trials\": [";
    for (std::size_t i = 0; i < lib.trials.size(); ++i) {
        meta += i ? ",\n  " : "\n  ";
        meta += "{\"file\": \"" + json_escape(std::filesystem::path(lib.trials[i].file).filename().string()) +
                "\", \"frames\": " + std::to_string(lib.trials[i].frames) +
                ", \"poses_kept\": " + std::to_string(lib.trials[i].poses_kept) + "}";
    }
    meta += "]}\n";
    silo_file_builder b;
    b.add_array<silo::library_header>(silo::tag_library_header, std::span<const silo::library_header>(&lib.header, 1));
    b.add_array<silo::pose_record>(silo::tag_poses, lib.poses);
    b.add_array<silo::view_direction>(silo::tag_view_directions, lib.directions);
    b.add_array<silo::silhouette_descriptor>(silo::tag_views, lib.views);
    b.add_section(silo::tag_metadata, {reinterpret_cast<const unsigned char*>(meta.data()), meta.size()});
    if (lib.neighbour_header.max_neighbours && lib.neighbour_header.pose_count == lib.poses.size()) {
        std::vector<unsigned char> nb(sizeof(silo::pose_neighbour_header) + lib.neighbour_rows.size() * sizeof(std::uint32_t));
        std::memcpy(nb.data(), &lib.neighbour_header, sizeof lib.neighbour_header);
        if (!lib.neighbour_rows.empty())
            std::memcpy(nb.data() + sizeof lib.neighbour_header, lib.neighbour_rows.data(), lib.neighbour_rows.size() * sizeof(std::uint32_t));
        b.add_section(silo::tag_pose_neighbours, nb, lib.neighbour_header.pose_count, 0);
    }
    return b.serialize();
}

} // namespace silo::io
