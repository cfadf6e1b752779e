// ASF/AMC reader (see silo/io/asf_amc.hpp).
//
// Both files are line-oriented, so both parsers read logical lines: the
// whitespace tokens of one line, split again at '(' ')' ',' (the Acclaim spec
// treats those as whitespace: "limits (-160.0 20.0)"), with '#' comments
// dropped.  Every token keeps its line/column for error messages.
#include "silo/io/asf_amc.hpp"

#include "text_cursor.hpp"

#include <Eigen/Geometry>

#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <unordered_map>
#include <utility>

namespace silo::io {

std::string_view to_string(asf_dof d) noexcept {
    switch (d) {
    case asf_dof::rx: return "rx";
    case asf_dof::ry: return "ry";
    case asf_dof::rz: return "rz";
    case asf_dof::tx: return "tx";
    case asf_dof::ty: return "ty";
    case asf_dof::tz: return "tz";
    case asf_dof::l: return "l";
    }
    return "?";
}

int asf_skeleton::find_bone(std::string_view n) const noexcept {
    for (std::size_t i = 0; i < bones.size(); ++i)
        if (bones[i].name == n) return static_cast<int>(i);
    return -1;
}

namespace {

using detail::iequals;
using detail::parse_double;
using detail::parse_size;
using detail::text_cursor;
using detail::token;

constexpr double rad_to_deg = 180.0 / std::numbers::pi;

std::string quoted(std::string_view s) {
    if (s.size() > 40) return "'" + std::string(s.substr(0, 40)) + "...'";
    return "'" + std::string(s) + "'";
}

std::string number_text(double v) {
    char buf[64];
    const int n = std::snprintf(buf, sizeof buf, "%.6g", v);
    return std::string(buf, static_cast<std::size_t>(n > 0 ? n : 0));
}

bool starts_with_colon(const token& t) { return !t.text.empty() && t.text.front() == ':'; }

bool dof_from_name(std::string_view s, asf_dof& d) {
    static constexpr std::pair<std::string_view, asf_dof> names[] = {
        {"rx", asf_dof::rx}, {"ry", asf_dof::ry}, {"rz", asf_dof::rz}, {"tx", asf_dof::tx},
        {"ty", asf_dof::ty}, {"tz", asf_dof::tz}, {"l", asf_dof::l},
    };
    for (const auto& [n, v] : names)
        if (iequals(s, n)) {
            d = v;
            return true;
        }
    return false;
}

int dof_axis(asf_dof d) { return static_cast<int>(d) % 3; }

// A limit bound: a number, or inf / -inf (the spec's unbounded limit).
bool parse_bound(std::string_view s, double& v) {
    if (parse_double(s, v)) return true;
    std::string_view body = s;
    double sign = 1;
    if (!body.empty() && (body.front() == '-' || body.front() == '+')) {
        if (body.front() == '-') sign = -1;
        body.remove_prefix(1);
    }
    if (iequals(body, "inf") || iequals(body, "infinity")) {
        v = sign * std::numeric_limits<double>::infinity();
        return true;
    }
    return false;
}

// Rotation order "XYZ" -> C = Rz * Ry * Rx: the first letter is applied first.
Eigen::Matrix3d axis_rotation(const Eigen::Vector3d& angles_deg, std::string_view order) {
    Eigen::Matrix3d c = Eigen::Matrix3d::Identity();
    for (char ch : order) {
        const int a = ch - 'X';
        c = Eigen::AngleAxisd(angles_deg[a] / rad_to_deg, Eigen::Vector3d::Unit(a)).toRotationMatrix() * c;
    }
    return c;
}

// Logical lines over a text_cursor (see the file comment).
class line_reader {
public:
    line_reader(std::span<const char> text, std::string_view source, std::size_t max_line)
        : cur_(text, source, max_line), max_line_(max_line) {}

    /// Read the next line that has tokens.  At the end of the input: true, eof() and no pieces.
    bool next(parse_result& err) {
        pieces_.clear();
        for (;;) {
            if (cur_.at_end()) {
                eof_ = true;
                eol_ = cur_.here();
                return true;
            }
            for (;;) {
                token t;
                if (!cur_.next_inline(t, err)) return false;
                if (t.empty()) break;
                if (t.text.front() == '#') {
                    cur_.rest_of_line();
                    break;
                }
                split(t);
            }
            eol_ = cur_.here();
            // next_inline only checks the length after a token; a line can also end in blanks or a comment.
            if (cur_.column() - 1 > max_line_) {
                err = cur_.error(parse_status::limit_exceeded, eol_,
                                 "line is longer than the limit of " + std::to_string(max_line_) + " bytes");
                return false;
            }
            cur_.eat_newline();
            if (!pieces_.empty()) return true;
        }
    }

    bool eof() const noexcept { return eof_; }
    const std::vector<token>& pieces() const noexcept { return pieces_; }
    const token& first() const noexcept { return pieces_.front(); }
    /// Where the current line ends (its newline, or the end of the input).
    const token& end_of_line() const noexcept { return eol_; }

    parse_result error(parse_status s, const token& at, std::string message) const {
        return cur_.error(s, at, std::move(message));
    }

private:
    static bool is_separator(char c) { return c == '(' || c == ')' || c == ','; }
    void split(const token& t) {
        const std::string_view s = t.text;
        std::size_t i = 0;
        while (i < s.size()) {
            while (i < s.size() && is_separator(s[i])) ++i;
            std::size_t j = i;
            while (j < s.size() && !is_separator(s[j])) ++j;
            if (j > i) pieces_.push_back(token{s.substr(i, j - i), t.line, t.column + i, t.offset + i});
            i = j;
        }
    }

    text_cursor cur_;
    std::size_t max_line_;
    std::vector<token> pieces_;
    token eol_;
    bool eof_ = false;
};

// ---------------------------------------------------------------------------------------------
// ASF

class asf_parser {
public:
    asf_parser(std::span<const char> text, const asf_options& o, std::string_view source)
        : in_(text, source, o.max_line_length), opt_(o) {}

    parse_result run(asf_skeleton& out) {
        parse_result err;
        if (!in_.next(err)) return err;
        if (in_.eof()) return in_.error(parse_status::unexpected_end, in_.end_of_line(), "empty file, expected an ASF skeleton");
        while (!in_.eof()) {
            const token k = in_.first();
            bool ok = false;
            if (!starts_with_colon(k)) {
                return in_.error(parse_status::unexpected_token, k,
                                 "expected a ':' keyword such as :units, :root or :bonedata, found " + quoted(k.text));
            } else if (iequals(k.text, ":version") || iequals(k.text, ":name")) {
                std::string value;
                for (std::size_t i = 1; i < in_.pieces().size(); ++i) {
                    if (i > 1) value += ' ';
                    value += in_.pieces()[i].text;
                }
                (iequals(k.text, ":version") ? s_.version : s_.name) = std::move(value);
                ok = in_.next(err);
            } else if (iequals(k.text, ":units")) {
                ok = once(seen_units_, k, err) && parse_units(err);
            } else if (iequals(k.text, ":root")) {
                ok = once(seen_root_, k, err) && parse_root(err);
            } else if (iequals(k.text, ":bonedata")) {
                ok = once(seen_bonedata_, k, err) && parse_bonedata(err);
            } else if (iequals(k.text, ":hierarchy")) {
                ok = once(seen_hierarchy_, k, err) && parse_hierarchy(err);
            } else {
                // :documentation, :skin and other sections we do not use: skip to the next keyword.
                ok = skip_section(err);
            }
            if (!ok) return err;
        }
        // All three are required, so that a file cut short is not taken for a smaller skeleton.
        for (const auto& [seen, name] : {std::pair{seen_root_, ":root"}, std::pair{seen_bonedata_, ":bonedata"},
                                         std::pair{seen_hierarchy_, ":hierarchy"}})
            if (!seen)
                return in_.error(parse_status::unexpected_end, in_.end_of_line(),
                                 std::string("file ends without a ") + name + " section");
        if (!finish(err)) return err;
        out = std::move(s_);
        return {};
    }

    void set_source(std::string_view s) { s_.source = std::string(s); }

private:
    bool once(bool& seen, const token& k, parse_result& err) {
        if (seen) {
            err = in_.error(parse_status::unexpected_token, k, "second " + std::string(k.text) + " section");
            return false;
        }
        seen = true;
        return true;
    }

    bool skip_section(parse_result& err) {
        do {
            if (!in_.next(err)) return false;
        } while (!in_.eof() && !starts_with_colon(in_.first()));
        return true;
    }

    // The current line must have exactly `n` pieces.
    bool exact_pieces(std::size_t n, std::string_view what, parse_result& err) {
        const auto& p = in_.pieces();
        if (p.size() < n) {
            err = in_.error(parse_status::unexpected_end, in_.end_of_line(),
                            "line ends, expected " + std::to_string(n - 1) + " value(s) after " + std::string(what));
            return false;
        }
        if (p.size() > n) {
            err = in_.error(parse_status::unexpected_token, p[n],
                            "unexpected " + quoted(p[n].text) + " after " + std::string(what));
            return false;
        }
        return true;
    }

    bool number(const token& t, double& v, std::string_view what, parse_result& err) {
        if (!parse_double(t.text, v)) {
            err = in_.error(parse_status::bad_number, t, "bad number " + quoted(t.text) + " for " + std::string(what));
            return false;
        }
        return true;
    }

    // "key x y z" on the current line.
    bool vector3(Eigen::Vector3d& v, std::string_view what, parse_result& err) {
        if (!exact_pieces(4, what, err)) return false;
        for (int i = 0; i < 3; ++i)
            if (!number(in_.pieces()[static_cast<std::size_t>(i) + 1], v[i], what, err)) return false;
        return true;
    }

    bool rotation_order(const token& t, std::string& out, parse_result& err) {
        bool ok = t.text.size() == 3;
        bool used[3] = {false, false, false};
        std::string o;
        for (char c : t.text) {
            if (c >= 'a' && c <= 'z') c = static_cast<char>(c - 'a' + 'A');
            const int a = c - 'X';
            if (a < 0 || a > 2 || used[a]) {
                ok = false;
                break;
            }
            used[a] = true;
            o += c;
        }
        if (!ok) {
            err = in_.error(parse_status::unexpected_token, t,
                            "bad rotation order " + quoted(t.text) + ", expected a permutation of XYZ");
            return false;
        }
        out = std::move(o);
        return true;
    }

    bool parse_units(parse_result& err) {
        // Entries may follow on the keyword line or on the lines after it.
        std::size_t i = 1;
        for (;;) {
            const auto& p = in_.pieces();
            for (; i < p.size(); i += 2) {
                const token key = p[i];
                if (i + 1 >= p.size()) {
                    err = in_.error(parse_status::unexpected_end, in_.end_of_line(),
                                    "line ends, expected a value after " + quoted(key.text));
                    return false;
                }
                const token val = p[i + 1];
                if (iequals(key.text, "mass") || iequals(key.text, "length")) {
                    double v = 0;
                    if (!number(val, v, key.text, err)) return false;
                    if (!(v > 0)) {
                        err = in_.error(parse_status::invalid_value, val,
                                        "units " + std::string(key.text) + " must be positive, found " + quoted(val.text));
                        return false;
                    }
                    (iequals(key.text, "mass") ? s_.mass : s_.length) = v;
                } else if (iequals(key.text, "angle")) {
                    if (iequals(val.text, "deg") || iequals(val.text, "degree") || iequals(val.text, "degrees")) {
                        s_.angles_in_degrees = true;
                    } else if (iequals(val.text, "rad") || iequals(val.text, "radian") || iequals(val.text, "radians")) {
                        s_.angles_in_degrees = false;
                    } else {
                        err = in_.error(parse_status::unexpected_token, val,
                                        "bad angle unit " + quoted(val.text) + ", expected deg or rad");
                        return false;
                    }
                }
                // Other unit entries carry nothing we use; skip them.
            }
            if (!in_.next(err)) return false;
            if (in_.eof() || starts_with_colon(in_.first())) return true;
            i = 0;
        }
    }

    bool parse_root(parse_result& err) {
        if (!exact_pieces(1, ":root", err)) return false;
        for (;;) {
            if (!in_.next(err)) return false;
            if (in_.eof() || starts_with_colon(in_.first())) return true;
            const token k = in_.first();
            const auto& p = in_.pieces();
            if (iequals(k.text, "order")) {
                s_.root.order.clear();
                for (std::size_t i = 1; i < p.size(); ++i) {
                    asf_dof d{};
                    if (!dof_from_name(p[i].text, d) || d == asf_dof::l) {
                        err = in_.error(parse_status::unknown_channel, p[i],
                                        "unknown root order entry " + quoted(p[i].text) +
                                            ", expected TX, TY, TZ, RX, RY or RZ");
                        return false;
                    }
                    for (asf_dof e : s_.root.order)
                        if (e == d) {
                            err = in_.error(parse_status::invalid_value, p[i],
                                            "root order lists " + quoted(p[i].text) + " twice");
                            return false;
                        }
                    s_.root.order.push_back(d);
                }
            } else if (iequals(k.text, "axis")) {
                if (!exact_pieces(2, "axis", err) || !rotation_order(p[1], s_.root.axis_order, err)) return false;
            } else if (iequals(k.text, "position")) {
                if (!vector3(s_.root.position, "root position", err)) return false;
            } else if (iequals(k.text, "orientation")) {
                if (!vector3(s_.root.orientation, "root orientation", err)) return false;
            } else {
                err = in_.error(parse_status::unexpected_token, k,
                                "unknown :root field " + quoted(k.text) + ", expected order, axis, position or orientation");
                return false;
            }
        }
    }

    bool parse_bonedata(parse_result& err) {
        if (!exact_pieces(1, ":bonedata", err)) return false;
        if (!in_.next(err)) return false;
        while (!in_.eof() && !starts_with_colon(in_.first())) {
            const token k = in_.first();
            if (!iequals(k.text, "begin")) {
                err = in_.error(parse_status::unexpected_token, k,
                                "expected 'begin' of a bone in :bonedata, found " + quoted(k.text));
                return false;
            }
            if (!exact_pieces(1, "begin", err)) return false;
            if (!parse_bone(k, err)) return false;
        }
        return true;
    }

    // Reads from the line after 'begin' through 'end'; leaves the reader on the next line.
    bool parse_bone(const token& begin, parse_result& err) {
        if (s_.bones.size() >= opt_.max_bones) {
            err = in_.error(parse_status::limit_exceeded, begin,
                            "more than " + std::to_string(opt_.max_bones) + " bones (limit)");
            return false;
        }
        asf_bone b;
        std::string_view name_view;
        token name_token;
        bool have_dir = false, have_len = false, have_dof = false, have_limits = false;
        auto bone_label = [&] {
            return name_view.empty() ? std::string("begun at line ") + std::to_string(begin.line) : quoted(name_view);
        };
        if (!in_.next(err)) return false;
        for (;;) {
            if (in_.eof()) {
                err = in_.error(parse_status::unexpected_end, in_.end_of_line(),
                                "file ends inside bone " + bone_label() + ", expected 'end'");
                return false;
            }
            const token k = in_.first();
            const auto& p = in_.pieces();
            if (starts_with_colon(k) || iequals(k.text, "begin")) {
                err = in_.error(parse_status::unexpected_token, k,
                                "expected 'end' of bone " + bone_label() + " before " + quoted(k.text));
                return false;
            }
            if (iequals(k.text, "end")) {
                if (!exact_pieces(1, "end", err)) return false;
                break;
            }
            bool advance = true;
            if (iequals(k.text, "id")) {
                if (!exact_pieces(2, "id", err)) return false;
                if (!parse_size(p[1].text, b.id)) {
                    err = in_.error(parse_status::bad_number, p[1], "bad bone id " + quoted(p[1].text));
                    return false;
                }
            } else if (iequals(k.text, "name")) {
                if (!exact_pieces(2, "name", err)) return false;
                const token n = p[1];
                if (!name_view.empty()) {
                    err = in_.error(parse_status::unexpected_token, k, "second 'name' in bone " + quoted(name_view));
                    return false;
                }
                if (n.text == "root" || index_.count(n.text) != 0) {
                    err = in_.error(parse_status::duplicate_name, n,
                                    n.text == "root" ? std::string("bone name 'root' is reserved for the :root")
                                                     : "bone name " + quoted(n.text) + " used twice");
                    return false;
                }
                name_view = n.text;
                name_token = n;
                b.name = std::string(n.text);
                b.line = n.line;
                b.column = n.column;
            } else if (iequals(k.text, "direction")) {
                if (!vector3(b.direction, "direction", err)) return false;
                have_dir = true;
            } else if (iequals(k.text, "length")) {
                if (!exact_pieces(2, "length", err) || !number(p[1], b.length, "length", err)) return false;
                if (b.length < 0) {
                    err = in_.error(parse_status::invalid_value, p[1], "bone length must not be negative, found " +
                                                                           quoted(p[1].text));
                    return false;
                }
                have_len = true;
            } else if (iequals(k.text, "axis")) {
                // "axis ax ay az ORDER"; the order defaults to XYZ.
                if (p.size() != 4 && !exact_pieces(5, "axis", err)) return false;
                for (int i = 0; i < 3; ++i)
                    if (!number(p[static_cast<std::size_t>(i) + 1], b.axis_angles[i], "axis", err)) return false;
                if (p.size() == 5 && !rotation_order(p[4], b.axis_order, err)) return false;
            } else if (iequals(k.text, "dof")) {
                if (have_dof) {
                    err = in_.error(parse_status::unexpected_token, k, "second 'dof' in bone " + bone_label());
                    return false;
                }
                have_dof = true;
                for (std::size_t i = 1; i < p.size(); ++i) {
                    asf_dof d{};
                    if (!dof_from_name(p[i].text, d)) {
                        err = in_.error(parse_status::unknown_channel, p[i],
                                        "unknown dof " + quoted(p[i].text) + ", expected rx, ry, rz, tx, ty, tz or l");
                        return false;
                    }
                    for (asf_dof e : b.dofs)
                        if (e == d) {
                            err = in_.error(parse_status::invalid_value, p[i], "dof " + quoted(p[i].text) + " listed twice");
                            return false;
                        }
                    b.dofs.push_back(d);
                }
            } else if (iequals(k.text, "limits")) {
                if (have_limits || !have_dof) {
                    err = in_.error(parse_status::unexpected_token, k,
                                    have_limits ? "second 'limits' in bone " + bone_label()
                                                : "'limits' before 'dof' in bone " + bone_label());
                    return false;
                }
                have_limits = true;
                if (!parse_limits(b, bone_label(), err)) return false;
                advance = false; // parse_limits stops on the first line after the limits
            } else if (iequals(k.text, "bodymass") || iequals(k.text, "cofmass")) {
                double unused = 0;
                if (!exact_pieces(2, k.text, err) || !number(p[1], unused, k.text, err)) return false;
            } else {
                err = in_.error(parse_status::unexpected_token, k, "unknown bone field " + quoted(k.text));
                return false;
            }
            if (advance && !in_.next(err)) return false;
        }
        const token end = in_.first();
        const char* missing = name_view.empty() ? "name" : !have_dir ? "direction" : !have_len ? "length" : nullptr;
        if (missing) {
            err = in_.error(parse_status::unexpected_token, end,
                            "bone " + bone_label() + " has no '" + missing + "' before 'end'");
            return false;
        }
        index_.emplace(name_view, static_cast<int>(s_.bones.size()));
        name_tokens_.push_back(name_token);
        s_.bones.push_back(std::move(b));
        return in_.next(err);
    }

    // "limits (min max)" once per dof, the pairs on this line and the following ones.
    bool parse_limits(asf_bone& b, const std::string& label, parse_result& err) {
        const std::size_t need = 2 * b.dofs.size();
        std::vector<double> v;
        v.reserve(need);
        std::size_t i = 1;
        for (;;) {
            const auto& p = in_.pieces();
            for (; i < p.size(); ++i) {
                double x = 0;
                if (v.size() == need) {
                    err = in_.error(parse_status::count_mismatch, p[i],
                                    "bone " + label + " has more limits than its " + std::to_string(b.dofs.size()) +
                                        " dof(s)");
                    return false;
                }
                if (!parse_bound(p[i].text, x)) {
                    err = in_.error(parse_status::bad_number, p[i], "bad number " + quoted(p[i].text) + " in limits");
                    return false;
                }
                v.push_back(x);
            }
            if (!in_.next(err)) return false;
            if (v.size() == need) break;
            // A continuation line must start with a number; anything else means pairs are missing.
            double probe = 0;
            if (in_.eof() || !parse_bound(in_.first().text, probe)) {
                err = in_.error(parse_status::count_mismatch, in_.eof() ? in_.end_of_line() : in_.first(),
                                "bone " + label + " has " + std::to_string(b.dofs.size()) + " dof(s) but " +
                                    std::to_string(v.size()) + " limit values, expected " + std::to_string(need) +
                                    " (one (min max) pair per dof)");
                return false;
            }
            i = 0;
        }
        b.limits.resize(b.dofs.size());
        for (std::size_t d = 0; d < b.dofs.size(); ++d) b.limits[d] = channel_limit{v[2 * d], v[2 * d + 1], true};
        return true;
    }

    // ':hierarchy' begin / "parent child child ..." / end
    bool parse_hierarchy(parse_result& err) {
        if (!exact_pieces(1, ":hierarchy", err)) return false;
        if (!in_.next(err)) return false;
        if (in_.eof()) {
            err = in_.error(parse_status::unexpected_end, in_.end_of_line(), "file ends after :hierarchy, expected 'begin'");
            return false;
        }
        if (!iequals(in_.first().text, "begin")) {
            err = in_.error(parse_status::unexpected_token, in_.first(),
                            "expected 'begin' after :hierarchy, found " + quoted(in_.first().text));
            return false;
        }
        if (!exact_pieces(1, "begin", err)) return false;
        attached_.assign(s_.bones.size(), 0);
        for (;;) {
            if (!in_.next(err)) return false;
            if (in_.eof()) {
                err = in_.error(parse_status::unexpected_end, in_.end_of_line(), "file ends inside :hierarchy, expected 'end'");
                return false;
            }
            const auto& p = in_.pieces();
            const token k = p.front();
            if (starts_with_colon(k)) {
                err = in_.error(parse_status::unexpected_token, k, "expected 'end' of :hierarchy before " + quoted(k.text));
                return false;
            }
            if (iequals(k.text, "end")) {
                if (!exact_pieces(1, "end", err)) return false;
                return in_.next(err);
            }
            int parent = -1;
            if (k.text != "root" && !lookup(k, parent, err)) return false;
            for (std::size_t i = 1; i < p.size(); ++i) {
                int child = -1;
                if (p[i].text == "root") {
                    err = in_.error(parse_status::invalid_value, p[i], "the root cannot be a child");
                    return false;
                }
                if (!lookup(p[i], child, err)) return false;
                const auto c = static_cast<std::size_t>(child);
                if (child == parent || attached_[c]) {
                    err = in_.error(parse_status::invalid_value, p[i],
                                    child == parent ? "bone " + quoted(p[i].text) + " cannot be its own child"
                                                    : "bone " + quoted(p[i].text) + " has a second parent " + quoted(k.text));
                    return false;
                }
                attached_[c] = 1;
                s_.bones[c].parent = parent;
                (parent < 0 ? s_.root.children : s_.bones[static_cast<std::size_t>(parent)].children).push_back(child);
            }
        }
    }

    bool lookup(const token& t, int& index, parse_result& err) {
        const auto it = index_.find(t.text);
        if (it == index_.end()) {
            err = in_.error(parse_status::unknown_bone, t, "bone " + quoted(t.text) + " in :hierarchy is not in :bonedata");
            return false;
        }
        index = it->second;
        return true;
    }

    // Checks that need the whole file, and the unit conversions.
    bool finish(parse_result& err) {
        // Every bone must hang off the root (a :hierarchy cycle or a missing line leaves bones detached).
        std::vector<char> reached(s_.bones.size(), 0);
        std::vector<int> stack(s_.root.children.begin(), s_.root.children.end());
        while (!stack.empty()) {
            const auto b = static_cast<std::size_t>(stack.back());
            stack.pop_back();
            reached[b] = 1;
            for (int c : s_.bones[b].children) stack.push_back(c);
        }
        for (std::size_t i = 0; i < s_.bones.size(); ++i)
            if (!reached[i]) {
                err = in_.error(parse_status::invalid_value, name_tokens_[i],
                                "bone " + quoted(s_.bones[i].name) + " is not connected to the root in :hierarchy");
                return false;
            }
        const double to_deg = s_.angles_in_degrees ? 1.0 : rad_to_deg;
        s_.root.orientation *= to_deg;
        s_.root.axis = axis_rotation(s_.root.orientation, s_.root.axis_order);
        for (asf_bone& b : s_.bones) {
            b.axis_angles *= to_deg;
            b.axis = axis_rotation(b.axis_angles, b.axis_order);
            for (std::size_t d = 0; d < b.limits.size(); ++d)
                if (is_rotation(b.dofs[d])) {
                    b.limits[d].min *= to_deg;
                    b.limits[d].max *= to_deg;
                }
        }
        return true;
    }

    line_reader in_;
    const asf_options& opt_;
    asf_skeleton s_;
    std::unordered_map<std::string_view, int> index_; // keys view the input text, which outlives the parse
    std::vector<token> name_tokens_; // per bone, for messages about it after the parse
    std::vector<char> attached_;
    bool seen_units_ = false, seen_root_ = false, seen_bonedata_ = false, seen_hierarchy_ = false;
};

// ---------------------------------------------------------------------------------------------
// AMC

// Where each AMC value of one bone (or the root) goes in a frame row.
struct bone_map {
    std::string_view name;
    std::size_t joint = 0;
    std::vector<asf_dof> dofs;
    std::array<std::size_t, 7> rot_slot{}; ///< channel of each rotation dof
    std::size_t triple = 0;                ///< first of this joint's x/y/z position channels
    bool has_translation = false;
    bool is_root = false;
    Eigen::Matrix3d axis = Eigen::Matrix3d::Identity();
    Eigen::Vector3d direction = Eigen::Vector3d::Zero();
    std::vector<std::size_t> stretch_triples; ///< position triples of the joints an `l` dof moves
    std::size_t seen_in_frame = 0;
};

constexpr std::size_t no_triple = static_cast<std::size_t>(-1);

// The motion skeleton of an ASF: joints in depth-first order, plus the value map.
void build_skeleton(const asf_skeleton& s, motion& m, std::vector<bone_map>& maps) {
    maps.assign(s.bones.size() + 1, bone_map{});
    std::vector<std::size_t> joint_of(s.bones.size() + 1, 0); // 0 = root, 1 + i = bone i
    auto has_stretch = [&](int bone) {
        if (bone < 0) return false;
        for (asf_dof d : s.bones[static_cast<std::size_t>(bone)].dofs)
            if (d == asf_dof::l) return true;
        return false;
    };
    // Channels: one x/y/z position triple if anything translates the joint, then the
    // rotation dofs in reverse order (Acclaim applies the first listed first).
    auto add_joint = [&](joint&& j, bone_map* bm, const std::vector<asf_dof>& dofs, bool translated,
                         const std::vector<channel_limit>& limits) {
        j.first_channel = static_cast<int>(m.channel_count);
        std::size_t triple = no_triple;
        if (translated) {
            triple = m.channel_count;
            j.channels = {channel_type::x_position, channel_type::y_position, channel_type::z_position};
        }
        std::vector<std::size_t> rot_dofs;
        for (std::size_t d = 0; d < dofs.size(); ++d)
            if (is_rotation(dofs[d])) rot_dofs.push_back(d);
        for (auto it = rot_dofs.rbegin(); it != rot_dofs.rend(); ++it) {
            if (bm) bm->rot_slot[*it] = m.channel_count + j.channels.size();
            j.channels.push_back(static_cast<channel_type>(static_cast<int>(channel_type::x_rotation) + dof_axis(dofs[*it])));
        }
        if (!limits.empty()) {
            j.limits.assign(j.channels.size(), channel_limit{});
            for (std::size_t d = 0; d < dofs.size(); ++d)
                if (is_rotation(dofs[d]) && bm)
                    j.limits[bm->rot_slot[d] - m.channel_count] = limits[d];
        }
        m.channel_count += j.channels.size();
        m.joints.push_back(std::move(j));
        return triple;
    };

    // Root.
    {
        bone_map& bm = maps[0];
        bm.name = "root";
        bm.is_root = true;
        bm.dofs = s.root.order;
        for (asf_dof d : bm.dofs) bm.has_translation |= !is_rotation(d);
        joint j;
        j.name = "root";
        j.parent = -1;
        j.offset = s.root.position;
        j.axis = s.root.axis;
        bm.joint = 0;
        bm.triple = add_joint(std::move(j), &bm, bm.dofs, bm.has_translation, {});
    }
    // Bones, depth first, children in :hierarchy order.
    std::vector<int> stack(s.root.children.rbegin(), s.root.children.rend());
    while (!stack.empty()) {
        const int bi = stack.back();
        stack.pop_back();
        const asf_bone& b = s.bones[static_cast<std::size_t>(bi)];
        bone_map& bm = maps[static_cast<std::size_t>(bi) + 1];
        bm.name = b.name;
        bm.dofs = b.dofs;
        bm.axis = b.axis;
        bm.direction = b.direction;
        for (asf_dof d : b.dofs) bm.has_translation |= !is_rotation(d) && d != asf_dof::l;
        const bool stretched = has_stretch(b.parent);
        joint j;
        j.name = b.name;
        j.parent = static_cast<int>(joint_of[static_cast<std::size_t>(b.parent + 1)]);
        if (b.parent >= 0) {
            const asf_bone& pb = s.bones[static_cast<std::size_t>(b.parent)];
            j.offset = pb.direction * pb.length;
        }
        j.axis = b.axis;
        bm.joint = m.joints.size();
        joint_of[static_cast<std::size_t>(bi) + 1] = bm.joint;
        bm.triple = add_joint(std::move(j), &bm, b.dofs, bm.has_translation || stretched, b.limits);
        if (stretched) maps[static_cast<std::size_t>(b.parent) + 1].stretch_triples.push_back(bm.triple);
        if (b.children.empty()) {
            // The tip of a leaf bone.  It is an end site unless an `l` dof moves it.
            joint e;
            e.name = "EndSite_" + b.name;
            e.parent = static_cast<int>(bm.joint);
            e.offset = b.direction * b.length;
            const bool tip_stretched = has_stretch(bi);
            e.end_site = !tip_stretched;
            const std::size_t t = add_joint(std::move(e), nullptr, {}, tip_stretched, {});
            if (tip_stretched) bm.stretch_triples.push_back(t);
        }
        for (auto it = b.children.rbegin(); it != b.children.rend(); ++it) stack.push_back(*it);
    }
}

class amc_parser {
public:
    amc_parser(std::span<const char> text, const asf_skeleton& s, const amc_options& o, std::string_view source)
        : in_(text, source, o.max_line_length), skel_(s), opt_(o) {}

    parse_result run(motion& out) {
        parse_result err;
        if (!(opt_.frame_time > 0) || !std::isfinite(opt_.frame_time)) {
            err.status = parse_status::invalid_value;
            err.message = "amc_options::frame_time must be a positive number of seconds";
            return err;
        }
        motion m;
        m.format = motion_format::asf_amc;
        build_skeleton(skel_, m, maps_);
        for (std::size_t i = 0; i < maps_.size(); ++i) index_.emplace(maps_[i].name, i);
        degrees_ = skel_.angles_in_degrees;

        std::size_t frames = 0;
        std::array<double, 7> vals{};
        for (;;) {
            if (!in_.next(err)) return err;
            const token at = in_.eof() ? in_.end_of_line() : in_.first();
            if (in_.eof() || is_frame_number(at)) {
                if (frames > 0 && fully_specified_ && !check_complete(frames, at, err)) return err;
                if (in_.eof()) break;
                std::size_t n = 0;
                if (!parse_size(at.text, n)) {
                    err = in_.error(parse_status::bad_number, at, "bad frame number " + quoted(at.text));
                    return err;
                }
                if (in_.pieces().size() > 1) {
                    const token& x = in_.pieces()[1];
                    err = in_.error(parse_status::unexpected_token, x,
                                    "unexpected " + quoted(x.text) + " after frame number " + std::string(at.text));
                    return err;
                }
                if (n != frames + 1) {
                    err = in_.error(parse_status::invalid_value, at,
                                    frames == 0 ? "AMC frames are numbered from 1, found frame " + std::string(at.text)
                                                : "frame " + std::string(at.text) + " follows frame " +
                                                      std::to_string(frames) + ": frame numbers must be contiguous");
                    return err;
                }
                if (frames + 1 > opt_.max_frames) {
                    err = in_.error(parse_status::limit_exceeded, at,
                                    "more than " + std::to_string(opt_.max_frames) + " frames (limit)");
                    return err;
                }
                if (m.channel_count != 0 && frames + 1 > opt_.max_values / m.channel_count) {
                    err = in_.error(parse_status::limit_exceeded, at,
                                    std::to_string(frames + 1) + " frames x " + std::to_string(m.channel_count) +
                                        " channels is over the limit of " + std::to_string(opt_.max_values) + " values");
                    return err;
                }
                ++frames;
                m.values.resize(frames * m.channel_count, 0.0);
                continue;
            }
            if (starts_with_colon(at)) {
                if (!header_keyword(at, frames, err)) return err;
                continue;
            }
            if (frames == 0) {
                err = in_.error(parse_status::unexpected_token, at,
                                "expected a frame number before bone data, found " + quoted(at.text));
                return err;
            }
            // "bone v1 v2 ..."
            const auto it = index_.find(at.text);
            if (it == index_.end()) {
                err = in_.error(parse_status::unknown_bone, at, "bone " + quoted(at.text) + " is not in the ASF");
                return err;
            }
            bone_map& bm = maps_[it->second];
            const std::string prefix = "frame " + std::to_string(frames) + ": bone " + quoted(bm.name);
            if (bm.seen_in_frame == frames) {
                err = in_.error(parse_status::duplicate_name, at, prefix + " is listed twice");
                return err;
            }
            bm.seen_in_frame = frames;
            const auto& p = in_.pieces();
            const std::size_t nv = p.size() - 1;
            if (nv != bm.dofs.size()) {
                err = in_.error(parse_status::count_mismatch, nv < bm.dofs.size() ? in_.end_of_line() : p[bm.dofs.size() + 1],
                                prefix + " has " + std::to_string(nv) + " values, expected " +
                                    std::to_string(bm.dofs.size()));
                return err;
            }
            for (std::size_t i = 0; i < nv; ++i)
                if (!parse_double(p[i + 1].text, vals[i])) {
                    err = in_.error(parse_status::bad_number, p[i + 1], prefix + ": bad number " + quoted(p[i + 1].text));
                    return err;
                }
            apply(bm, vals, m.frame(frames - 1));
        }
        if (frames == 0) {
            err = in_.error(parse_status::unexpected_end, in_.end_of_line(), "file ends without any frame");
            return err;
        }
        m.frame_count = frames;
        m.frame_time = opt_.frame_time;
        m.meters_per_unit = skel_.meters_per_unit();
        m.units = "ASF length units: 1 unit = 1/" + number_text(skel_.length) + " inch = " +
                  number_text(m.meters_per_unit) + " m (:units length " + number_text(skel_.length) + ")";
        m.root_rule = root_offset_rule::add;
        m.root_rule_reason = "ASF :root position is a translation preset, added to the AMC root translation";
        out = std::move(m);
        return {};
    }

private:
    static bool is_frame_number(const token& t) {
        const char c = t.text.front();
        return (c >= '0' && c <= '9') || ((c == '+' || c == '-') && t.text.size() > 1 && t.text[1] >= '0' && t.text[1] <= '9');
    }

    bool header_keyword(const token& k, std::size_t frames, parse_result& err) {
        if (frames > 0) {
            err = in_.error(parse_status::unexpected_token, k, "header keyword " + quoted(k.text) + " after the first frame");
            return false;
        }
        if (iequals(k.text, ":FULLY-SPECIFIED")) {
            fully_specified_ = true;
        } else if (iequals(k.text, ":DEGREES")) {
            degrees_ = true;
        } else if (iequals(k.text, ":RADIANS")) {
            degrees_ = false;
        } else {
            err = in_.error(parse_status::unexpected_token, k,
                            "unknown AMC keyword " + quoted(k.text) + ", expected :FULLY-SPECIFIED, :DEGREES or :RADIANS");
            return false;
        }
        if (in_.pieces().size() > 1) {
            const token& x = in_.pieces()[1];
            err = in_.error(parse_status::unexpected_token, x, "unexpected " + quoted(x.text) + " after " + std::string(k.text));
            return false;
        }
        return true;
    }

    bool check_complete(std::size_t frame, const token& at, parse_result& err) {
        for (const bone_map& bm : maps_)
            if (!bm.dofs.empty() && bm.seen_in_frame != frame) {
                err = in_.error(parse_status::count_mismatch, at,
                                "frame " + std::to_string(frame) + ": bone " + quoted(bm.name) +
                                    " is missing (the AMC is :FULLY-SPECIFIED)");
                return false;
            }
        return true;
    }

    void apply(const bone_map& bm, const std::array<double, 7>& v, std::span<double> row) const {
        Eigen::Vector3d t = Eigen::Vector3d::Zero();
        double stretch = 0;
        bool stretched = false;
        for (std::size_t i = 0; i < bm.dofs.size(); ++i) {
            const asf_dof d = bm.dofs[i];
            if (is_rotation(d)) {
                row[bm.rot_slot[i]] = degrees_ ? v[i] : v[i] * rad_to_deg;
            } else if (d == asf_dof::l) {
                stretch = v[i];
                stretched = true;
            } else {
                t[dof_axis(d)] = v[i];
            }
        }
        if (bm.has_translation) {
            // The root translates in global axes; a bone in its own axis frame.
            const Eigen::Vector3d tp = bm.is_root ? t : Eigen::Vector3d(bm.axis * t);
            for (int k = 0; k < 3; ++k) row[bm.triple + static_cast<std::size_t>(k)] += tp[k];
        }
        if (stretched)
            for (std::size_t c : bm.stretch_triples)
                for (int k = 0; k < 3; ++k) row[c + static_cast<std::size_t>(k)] += bm.direction[k] * stretch;
    }

    line_reader in_;
    const asf_skeleton& skel_;
    const amc_options& opt_;
    std::vector<bone_map> maps_;
    std::unordered_map<std::string_view, std::size_t> index_; // keys view skel_'s names
    bool fully_specified_ = false;
    bool degrees_ = true;
};

} // namespace

parse_result read_asf(std::span<const char> text, asf_skeleton& out, const asf_options& options,
                      std::string_view source_name) {
    asf_parser p(text, options, source_name);
    p.set_source(source_name);
    return p.run(out);
}

parse_result read_asf_file(const std::string& path, asf_skeleton& out, const asf_options& options) {
    std::string text;
    parse_result r = detail::read_file(path, text);
    if (!r) return r;
    return read_asf(std::span<const char>(text.data(), text.size()), out, options, path);
}

parse_result read_amc(std::span<const char> text, const asf_skeleton& skeleton, motion& out, const amc_options& options,
                      std::string_view source_name) {
    amc_parser p(text, skeleton, options, source_name);
    parse_result r = p.run(out);
    if (r) out.source = std::string(source_name);
    else if (r.source.empty()) r.source = std::string(source_name);
    return r;
}

parse_result read_amc_file(const std::string& path, const asf_skeleton& skeleton, motion& out,
                           const amc_options& options) {
    std::string text;
    parse_result r = detail::read_file(path, text);
    if (!r) return r;
    return read_amc(std::span<const char>(text.data(), text.size()), skeleton, out, options, path);
}

} // namespace silo::io
