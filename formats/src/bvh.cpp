// BVH reader and writer (see silo/io/bvh.hpp).
#include "silo/io/bvh.hpp"

#include "text_cursor.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <utility>

namespace silo::io {
namespace {

using detail::iequals;
using detail::parse_double;
using detail::parse_size;
using detail::text_cursor;
using detail::token;

bool channel_from_name(std::string_view s, channel_type& c) {
    static constexpr std::pair<std::string_view, channel_type> names[] = {
        {"Xposition", channel_type::x_position}, {"Yposition", channel_type::y_position},
        {"Zposition", channel_type::z_position}, {"Xrotation", channel_type::x_rotation},
        {"Yrotation", channel_type::y_rotation}, {"Zrotation", channel_type::z_rotation},
    };
    for (const auto& [n, t] : names)
        if (iequals(s, n)) {
            c = t;
            return true;
        }
    return false;
}

std::string_view channel_name(channel_type c) {
    switch (c) {
    case channel_type::x_position: return "Xposition";
    case channel_type::y_position: return "Yposition";
    case channel_type::z_position: return "Zposition";
    case channel_type::x_rotation: return "Xrotation";
    case channel_type::y_rotation: return "Yrotation";
    case channel_type::z_rotation: return "Zrotation";
    }
    return "?";
}

// Built with append(): GCC 12 at -O3 warns falsely (-Wrestrict, PR 105651) on "'" + std::string(...).
std::string quoted(std::string_view s) {
    std::string r;
    r.reserve(s.size() + 6);
    r += '\'';
    r.append(s.substr(0, 40));
    if (s.size() > 40) r += "...";
    r += '\'';
    return r;
}

class bvh_parser {
public:
    bvh_parser(std::span<const char> text, const bvh_options& o, std::string_view source)
        : cur_(text, source, o.max_line_length), opt_(o) {}

    parse_result run(motion& out) {
        motion m;
        m.format = motion_format::bvh;
        parse_result err;
        token t;
        if (!cur_.next(t, err)) return err;
        if (t.empty()) return cur_.error(parse_status::unexpected_end, t, "empty file, expected HIERARCHY");
        if (t.text != "HIERARCHY")
            return cur_.error(parse_status::unexpected_token, t, "expected HIERARCHY, found " + quoted(t.text));
        if (!cur_.next(t, err)) return err;
        bool any_root = false;
        while (t.text == "ROOT") {
            any_root = true;
            if (!parse_joint(m, -1, 0, err)) return err;
            if (!cur_.next(t, err)) return err;
        }
        if (!any_root) {
            if (t.empty()) return cur_.error(parse_status::unexpected_end, t, "file ends after HIERARCHY, expected ROOT");
            return cur_.error(parse_status::unexpected_token, t, "expected ROOT, found " + quoted(t.text));
        }
        if (t.empty()) return cur_.error(parse_status::unexpected_end, t, "file ends after the hierarchy, expected MOTION");
        if (t.text != "MOTION")
            return cur_.error(parse_status::unexpected_token, t, "expected MOTION or ROOT, found " + quoted(t.text));
        if (!parse_motion(m, err)) return err;
        choose_root_rule(m);
        out = std::move(m);
        return {};
    }

private:
    // "OFFSET x y z" after the opening brace.
    bool parse_offset(Eigen::Vector3d& o, parse_result& err) {
        token t;
        if (!cur_.next(t, err)) return false;
        if (t.text != "OFFSET") {
            err = t.empty() ? cur_.error(parse_status::unexpected_end, t, "file ends inside a joint, expected OFFSET")
                            : cur_.error(parse_status::unexpected_token, t, "expected OFFSET, found " + quoted(t.text));
            return false;
        }
        for (int i = 0; i < 3; ++i) {
            if (!cur_.next(t, err)) return false;
            if (!number(t, o[i], "OFFSET value", err)) return false;
        }
        return true;
    }

    bool number(const token& t, double& v, std::string_view what, parse_result& err) {
        if (t.empty()) {
            err = cur_.error(parse_status::unexpected_end, t, "file ends, expected " + std::string(what));
            return false;
        }
        if (!parse_double(t.text, v)) {
            err = cur_.error(parse_status::bad_number, t, "bad number " + quoted(t.text) + " for " + std::string(what));
            return false;
        }
        return true;
    }

    bool expect(std::string_view what, parse_result& err) {
        token t;
        if (!cur_.next(t, err)) return false;
        if (t.text == what) return true;
        err = t.empty() ? cur_.error(parse_status::unexpected_end, t, "file ends, expected '" + std::string(what) + "'")
                        : cur_.error(parse_status::unexpected_token, t,
                                     "expected '" + std::string(what) + "', found " + quoted(t.text));
        return false;
    }

    bool add_joint(motion& m, joint&& j, const token& at, parse_result& err) {
        if (m.joints.size() >= opt_.max_joints) {
            err = cur_.error(parse_status::limit_exceeded, at,
                             "more than " + std::to_string(opt_.max_joints) + " joints (limit)");
            return false;
        }
        m.joints.push_back(std::move(j));
        return true;
    }

    // After the ROOT/JOINT keyword: name { OFFSET CHANNELS children }
    bool parse_joint(motion& m, int parent, std::size_t depth, parse_result& err) {
        if (depth >= opt_.max_depth) {
            err = cur_.error_here(parse_status::limit_exceeded, "joints nested deeper than " +
                                                                    std::to_string(opt_.max_depth) + " (limit)");
            return false;
        }
        token name = cur_.rest_of_line();
        // A name directly followed by '{' on the same line ("JOINT Hips {") is split off.
        std::string_view n = name.text;
        bool brace_on_line = false;
        if (!n.empty() && n.back() == '{') {
            n.remove_suffix(1);
            while (!n.empty() && detail::is_space(n.back())) n.remove_suffix(1);
            brace_on_line = true;
        }
        if (n.empty()) {
            err = cur_.error(parse_status::unexpected_token, name, "expected a joint name");
            return false;
        }
        // A brace inside a name would make "NAME {" ambiguous (and not survive write_bvh): refuse it.
        if (n.find_first_of("{}") != std::string_view::npos) {
            err = cur_.error(parse_status::invalid_value, name, "joint name " + quoted(n) + " contains a brace");
            return false;
        }
        for (const joint& other : m.joints)
            if (!other.end_site && other.name == n) {
                err = cur_.error(parse_status::duplicate_name, name, "joint name " + quoted(n) + " used twice");
                return false;
            }
        joint j;
        j.name = std::string(n);
        j.parent = parent;
        j.first_channel = static_cast<int>(m.channel_count);
        if (!brace_on_line && !expect("{", err)) return false;
        if (!parse_offset(j.offset, err)) return false;

        token t;
        if (!cur_.next(t, err)) return false;
        if (t.text == "CHANNELS") {
            token count_tok;
            if (!cur_.next(count_tok, err)) return false;
            std::size_t count = 0;
            if (count_tok.empty()) {
                err = cur_.error(parse_status::unexpected_end, count_tok, "file ends, expected a channel count");
                return false;
            }
            if (!parse_size(count_tok.text, count) || count > 6) {
                err = cur_.error(parse_status::bad_number, count_tok,
                                 "bad channel count " + quoted(count_tok.text) + ", expected 0 to 6");
                return false;
            }
            if (m.channel_count + count > opt_.max_channels) {
                err = cur_.error(parse_status::limit_exceeded, count_tok,
                                 "more than " + std::to_string(opt_.max_channels) + " channels (limit)");
                return false;
            }
            for (std::size_t i = 0; i < count; ++i) {
                token c;
                if (!cur_.next(c, err)) return false;
                channel_type ct{};
                if (c.empty()) {
                    err = cur_.error(parse_status::unexpected_end, c, "file ends, expected a channel name");
                    return false;
                }
                if (!channel_from_name(c.text, ct)) {
                    err = cur_.error(parse_status::unknown_channel, c,
                                     "unknown channel " + quoted(c.text) +
                                         ", expected Xposition, Yposition, Zposition, Xrotation, Yrotation or Zrotation");
                    return false;
                }
                j.channels.push_back(ct);
            }
            m.channel_count += count;
            if (!cur_.next(t, err)) return false;
        }
        const int self = static_cast<int>(m.joints.size());
        if (!add_joint(m, std::move(j), name, err)) return false;

        for (;;) {
            if (t.text == "}") return true;
            if (t.text == "JOINT") {
                if (!parse_joint(m, self, depth + 1, err)) return false;
            } else if (t.text == "End") {
                token site;
                if (!cur_.next(site, err)) return false;
                if (!iequals(site.text, "Site")) {
                    err = cur_.error(parse_status::unexpected_token, site, "expected 'Site' after 'End'");
                    return false;
                }
                if (!parse_end_site(m, self, site, err)) return false;
            } else if (t.empty()) {
                err = cur_.error(parse_status::unexpected_end, t,
                                 "file ends inside joint " + quoted(m.joints[static_cast<std::size_t>(self)].name) +
                                     ", expected '}'");
                return false;
            } else {
                err = cur_.error(parse_status::unexpected_token, t,
                                 "expected JOINT, End Site or '}', found " + quoted(t.text));
                return false;
            }
            if (!cur_.next(t, err)) return false;
        }
    }

    bool parse_end_site(motion& m, int parent, const token& at, parse_result& err) {
        joint j;
        j.name = "EndSite_" + m.joints[static_cast<std::size_t>(parent)].name;
        j.parent = parent;
        j.end_site = true;
        j.first_channel = static_cast<int>(m.channel_count);
        if (!expect("{", err)) return false;
        if (!parse_offset(j.offset, err)) return false;
        if (!expect("}", err)) return false;
        return add_joint(m, std::move(j), at, err);
    }

    bool parse_motion(motion& m, parse_result& err) {
        token t;
        // "Frames: N" (also "Frames : N")
        if (!cur_.next(t, err)) return false;
        if (t.text == "Frames") {
            if (!expect(":", err)) return false;
        } else if (t.text != "Frames:") {
            err = t.empty() ? cur_.error(parse_status::unexpected_end, t, "file ends after MOTION, expected 'Frames:'")
                            : cur_.error(parse_status::unexpected_token, t, "expected 'Frames:', found " + quoted(t.text));
            return false;
        }
        token ft;
        if (!cur_.next(ft, err)) return false;
        std::size_t frames = 0;
        if (ft.empty()) {
            err = cur_.error(parse_status::unexpected_end, ft, "file ends, expected the frame count");
            return false;
        }
        if (!parse_size(ft.text, frames)) {
            err = cur_.error(parse_status::bad_number, ft, "bad frame count " + quoted(ft.text));
            return false;
        }
        if (frames > opt_.max_frames) {
            err = cur_.error(parse_status::limit_exceeded, ft,
                             "frame count " + std::to_string(frames) + " is over the limit of " +
                                 std::to_string(opt_.max_frames));
            return false;
        }
        if (m.channel_count != 0 && frames > opt_.max_values / m.channel_count) {
            err = cur_.error(parse_status::limit_exceeded, ft,
                             std::to_string(frames) + " frames x " + std::to_string(m.channel_count) +
                                 " channels is over the limit of " + std::to_string(opt_.max_values) + " values");
            return false;
        }
        // "Frame Time: t"
        if (!cur_.next(t, err)) return false;
        if (t.text != "Frame") {
            err = t.empty() ? cur_.error(parse_status::unexpected_end, t, "file ends, expected 'Frame Time:'")
                            : cur_.error(parse_status::unexpected_token, t, "expected 'Frame Time:', found " + quoted(t.text));
            return false;
        }
        if (!cur_.next(t, err)) return false;
        if (t.text == "Time") {
            if (!expect(":", err)) return false;
        } else if (t.text != "Time:") {
            err = cur_.error(t.empty() ? parse_status::unexpected_end : parse_status::unexpected_token, t,
                             "expected 'Time:' after 'Frame'");
            return false;
        }
        token tt;
        if (!cur_.next(tt, err)) return false;
        if (!number(tt, m.frame_time, "Frame Time", err)) return false;
        if (!(m.frame_time > 0)) {
            err = cur_.error(parse_status::invalid_value, tt, "Frame Time must be positive, found " + quoted(tt.text));
            return false;
        }
        // The rest of the header line must be empty.
        token extra;
        if (!cur_.next_inline(extra, err)) return false;
        if (!extra.empty()) {
            err = cur_.error(parse_status::unexpected_token, extra, "unexpected " + quoted(extra.text) + " after Frame Time");
            return false;
        }
        cur_.eat_newline();

        m.frame_count = frames;
        const std::size_t nc = m.channel_count;
        // 'Frames:' is untrusted: every value takes at least two bytes of text, so reserve no
        // more than the rest of the input can hold and grow per frame (a short file that
        // declares millions of frames fails at its end without a huge allocation).
        m.values.clear();
        m.values.reserve(std::min(frames * nc, cur_.remaining() / 2 + nc));
        for (std::size_t f = 0; f < frames; ++f) {
            m.values.resize((f + 1) * nc);
            // Skip blank lines between frames.
            for (;;) {
                cur_.skip_inline_space();
                if (cur_.at_end()) {
                    err = cur_.error_here(parse_status::unexpected_end,
                                          "file ends after " + std::to_string(f) + " frames, expected " +
                                              std::to_string(frames) + " (Frames: line)");
                    return false;
                }
                if (!cur_.at_line_end()) break;
                cur_.eat_newline();
            }
            double* row = m.values.data() + f * nc;
            std::size_t k = 0;
            for (;;) {
                token v;
                if (!cur_.next_inline(v, err)) return false;
                if (v.empty()) {
                    if (k != nc) {
                        err = cur_.error(parse_status::count_mismatch, v,
                                         "frame " + std::to_string(f) + " has " + std::to_string(k) +
                                             " values, expected " + std::to_string(nc));
                        return false;
                    }
                    break;
                }
                if (k == nc) {
                    std::size_t extra_count = k + 1;
                    for (;;) {
                        token w;
                        if (!cur_.next_inline(w, err)) return false;
                        if (w.empty()) break;
                        ++extra_count;
                    }
                    err = cur_.error(parse_status::count_mismatch, v,
                                     "frame " + std::to_string(f) + " has " + std::to_string(extra_count) +
                                         " values, expected " + std::to_string(nc));
                    return false;
                }
                if (!parse_double(v.text, row[k])) {
                    err = cur_.error(parse_status::bad_number, v,
                                     "bad number " + quoted(v.text) + " in frame " + std::to_string(f));
                    return false;
                }
                ++k;
            }
            cur_.eat_newline();
        }
        // Only whitespace may follow the last frame.
        token rest;
        if (!cur_.next(rest, err)) return false;
        if (!rest.empty()) {
            err = cur_.error(parse_status::count_mismatch, rest,
                             "data after the last of the " + std::to_string(frames) + " frames declared by 'Frames:'");
            return false;
        }
        return true;
    }

    // The duplicated-offset detector (see bvh.hpp).
    static void choose_root_rule(motion& m) {
        m.root_rule = root_offset_rule::add;
        m.root_rule_reason = "ROOT OFFSET is added to the position channels";
        if (m.joints.empty()) return;
        const joint& r = m.joints.front();
        Eigen::Vector3d pos = Eigen::Vector3d::Zero();
        bool axis_seen[3] = {false, false, false};
        for (std::size_t c = 0; c < r.channels.size(); ++c)
            if (!is_rotation(r.channels[c])) {
                const int a = channel_axis(r.channels[c]);
                axis_seen[a] = true;
                if (m.frame_count > 0) pos[a] = m.values[static_cast<std::size_t>(r.first_channel) + c];
            }
        if (!(axis_seen[0] || axis_seen[1] || axis_seen[2])) {
            m.root_rule_reason = "root has no position channels; its OFFSET is its translation";
            return;
        }
        const double len = r.offset.norm();
        if (len == 0) {
            m.root_rule_reason = "ROOT OFFSET is 0 0 0, so adding and ignoring it agree";
            return;
        }
        if (m.frame_count == 0) return;
        const double tol = std::max(1e-4, 1e-3 * len);
        // An OFFSET within the tolerance of zero is not a duplicate of anything: the two readings
        // would differ by less than the tolerance, and adding is the format's own rule (fuzz_asf:
        // an ASF root position of 1e-5 over zero channels, written and read back, was dropped).
        if (len <= tol) {
            m.root_rule_reason = "ROOT OFFSET is within " + std::to_string(tol) + " of 0 0 0: it is added";
            return;
        }
        if ((pos - r.offset).norm() <= tol) {
            m.root_rule = root_offset_rule::ignore;
            m.root_rule_reason = "ROOT OFFSET equals frame 0's root position channels: the channels are absolute "
                                 "and the OFFSET duplicates them, so it is ignored";
        } else {
            m.root_rule_reason = "ROOT OFFSET differs from frame 0's root position channels: the channels are "
                                 "relative to it, so it is added";
        }
    }

    text_cursor cur_;
    const bvh_options& opt_;
};

void append_number(std::string& s, double v) {
    char buf[64];
    if (v == 0) v = 0; // no "-0"
    const int n = std::snprintf(buf, sizeof buf, "%.9g", v);
    s.append(buf, static_cast<std::size_t>(n > 0 ? n : 0));
}

} // namespace

parse_result read_bvh(std::span<const char> text, motion& out, const bvh_options& options,
                      std::string_view source_name) {
    bvh_parser p(text, options, source_name);
    parse_result r = p.run(out);
    if (r) out.source = std::string(source_name);
    return r;
}

parse_result read_bvh_file(const std::string& path, motion& out, const bvh_options& options) {
    std::string text;
    parse_result r = detail::read_file(path, text);
    if (!r) return r;
    return read_bvh(std::span<const char>(text.data(), text.size()), out, options, path);
}

std::string write_bvh(const motion& m) {
    // Joints whose axis is not the identity are rewritten with Z Y X rotation channels
    // carrying C * R * C^T, so that the output needs no axis field.
    std::vector<bool> folded(m.joints.size(), false);
    std::vector<std::vector<channel_type>> out_channels(m.joints.size());
    for (std::size_t j = 0; j < m.joints.size(); ++j) {
        const joint& jt = m.joints[j];
        if (jt.end_site) continue;
        if (!jt.axis.isIdentity(1e-12)) {
            folded[j] = true;
            for (channel_type c : jt.channels)
                if (!is_rotation(c)) out_channels[j].push_back(c);
            out_channels[j].push_back(channel_type::z_rotation);
            out_channels[j].push_back(channel_type::y_rotation);
            out_channels[j].push_back(channel_type::x_rotation);
        } else {
            out_channels[j] = jt.channels;
        }
    }
    std::string s = "HIERARCHY\n";
    // Emit the tree in file order with explicit closes.
    std::vector<int> stack;
    auto indent = [&](std::size_t d) { s.append(d, '\t'); };
    for (std::size_t j = 0; j < m.joints.size(); ++j) {
        const joint& jt = m.joints[j];
        while (!stack.empty() && stack.back() != jt.parent) {
            stack.pop_back();
            indent(stack.size());
            s += "}\n";
        }
        indent(stack.size());
        if (jt.end_site) {
            s += "End Site\n";
        } else {
            s += jt.parent < 0 ? "ROOT " : "JOINT ";
            s += jt.name;
            s += '\n';
        }
        indent(stack.size());
        s += "{\n";
        indent(stack.size() + 1);
        s += "OFFSET";
        Eigen::Vector3d off = jt.offset;
        // With the "ignore" rule the OFFSET is not used: write zeros so every reader agrees.
        if (jt.parent < 0 && m.root_rule == root_offset_rule::ignore) {
            bool has_pos = false;
            for (channel_type c : jt.channels) has_pos |= !is_rotation(c);
            if (has_pos) off.setZero();
        }
        for (int i = 0; i < 3; ++i) {
            s += ' ';
            append_number(s, off[i]);
        }
        s += '\n';
        if (!jt.end_site) {
            indent(stack.size() + 1);
            s += "CHANNELS ";
            s += std::to_string(out_channels[j].size());
            for (channel_type c : out_channels[j]) {
                s += ' ';
                s += channel_name(c);
            }
            s += '\n';
        }
        stack.push_back(static_cast<int>(j));
    }
    while (!stack.empty()) {
        stack.pop_back();
        indent(stack.size());
        s += "}\n";
    }
    s += "MOTION\nFrames: ";
    s += std::to_string(m.frame_count);
    s += "\nFrame Time: ";
    {
        char buf[64];
        const int n = std::snprintf(buf, sizeof buf, "%.9g", m.frame_time);
        s.append(buf, static_cast<std::size_t>(n > 0 ? n : 0));
    }
    s += '\n';
    for (std::size_t f = 0; f < m.frame_count; ++f) {
        const auto row = m.frame(f);
        bool first = true;
        auto put = [&](double v) {
            if (!first) s += ' ';
            first = false;
            append_number(s, v);
        };
        for (std::size_t j = 0; j < m.joints.size(); ++j) {
            const joint& jt = m.joints[j];
            if (jt.end_site) continue;
            const double* v = row.data() + jt.first_channel;
            if (!folded[j]) {
                for (std::size_t c = 0; c < jt.channels.size(); ++c) put(v[c]);
                continue;
            }
            for (std::size_t c = 0; c < jt.channels.size(); ++c)
                if (!is_rotation(jt.channels[c])) put(v[c]);
            const Eigen::Matrix3d r = jt.axis * rotation_from_channels(jt.channels, std::span<const double>(v, jt.channels.size())) *
                                      jt.axis.transpose();
            // R = Rz(a) Ry(b) Rx(c)
            const Eigen::Vector3d zyx = r.eulerAngles(2, 1, 0) * (180.0 / std::numbers::pi);
            put(zyx[0]);
            put(zyx[1]);
            put(zyx[2]);
        }
        s += '\n';
    }
    return s;
}

} // namespace silo::io
