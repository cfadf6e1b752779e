// glTF 2.0 export of animated skeletons (see gltf_export.hpp).
//
// The asset is built as a tinygltf::Model with one buffer and serialised to
// GLB in memory; files are then written by us, atomically.  (tinygltf's own
// file writers neither check write errors nor write atomically.)  For
// .gltf + .bin the JSON chunk of that GLB gets the buffer's uri and is
// pretty-printed, so both containers hold the same asset.
#include "silo/io/gltf_export.hpp"

#include <tiny_gltf.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <numbers>
#include <sstream>
#include <string_view>

#include <unistd.h>

namespace silo::io {

namespace {

bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }
bool finite(const Eigen::Quaterniond& q) { return q.coeffs().allFinite(); }

// --- meshes ------------------------------------------------------------------

struct mesh_data {
    std::vector<float> positions, normals, colors; // 3 per vertex, in the bind (rest) pose
    std::vector<std::uint16_t> joints;             // 1 per vertex
    std::vector<std::uint32_t> indices;
};

// Right-handed orthonormal (u, v, d): u x v = d.
void frame_around(const Eigen::Vector3d& d, Eigen::Vector3d& u, Eigen::Vector3d& v) {
    Eigen::Index k = 0;
    d.cwiseAbs().minCoeff(&k);
    u = d.cross(Eigen::Vector3d::Unit(k)).normalized();
    v = d.cross(u);
}

class mesh_builder {
public:
    mesh_builder(mesh_data& m, const Eigen::Isometry3d& bind, int joint, const Eigen::Vector3f& color)
        : m_(m), bind_(bind), joint_(static_cast<std::uint16_t>(joint)), color_(color) {}

    std::uint32_t vertex(const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
        const Eigen::Vector3d wp = bind_ * p;
        const Eigen::Vector3d wn = (bind_.linear() * n).normalized();
        for (int i = 0; i < 3; ++i) {
            m_.positions.push_back(static_cast<float>(wp[i]));
            m_.normals.push_back(static_cast<float>(wn[i]));
            m_.colors.push_back(color_[i]);
        }
        m_.joints.push_back(joint_);
        return static_cast<std::uint32_t>(m_.joints.size() - 1);
    }
    void triangle(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
        m_.indices.insert(m_.indices.end(), {a, b, c});
    }

private:
    mesh_data& m_;
    Eigen::Isometry3d bind_;
    std::uint16_t joint_;
    Eigen::Vector3f color_;
};

// Tapered capsule: south pole, `rings` rings per hemisphere, north pole.  The
// poles are single vertices (triangle fans) so no triangle is degenerate.
// Elliptic sections (joint_part::radius_a_v > 0): semi-axes (ru, rv) across and rc
// = min(ru, rv) along the part; a ring point at (theta, phi) of the end ellipsoid is
// c + ru cos(phi) cos(theta) u + rv cos(phi) sin(theta) v + rc sin(phi) d, and its
// normal the ellipsoid's gradient there.  Circular sections are the case ru = rv = rc.
void add_capsule(mesh_builder& mb, const joint_part& p, int segments, int rings) {
    Eigen::Vector3d a = p.a, b = p.b, d = b - a;
    const double len = d.norm();
    d = len > 0 ? Eigen::Vector3d(d / len) : Eigen::Vector3d::UnitY();
    Eigen::Vector3d u, v;
    frame_around(d, u, v);
    if (Eigen::Vector3d w = p.u - p.u.dot(d) * d; w.norm() > 1e-9) { // the caller's section axis
        u = w.normalized();
        v = d.cross(u);
    }
    const double ru_a = p.radius_a, ru_b = p.radius_b;
    const double rv_a = p.radius_a_v > 0 ? p.radius_a_v : ru_a, rv_b = p.radius_b_v > 0 ? p.radius_b_v : ru_b;
    const double rc_a = std::min(ru_a, rv_a), rc_b = std::min(ru_b, rv_b);
    const double half_pi = std::numbers::pi / 2;
    const std::uint32_t south = mb.vertex(a - rc_a * d, -d);
    std::vector<std::uint32_t> prev, ring(static_cast<std::size_t>(segments));
    // Ring k of 2*rings: k < rings on the hemisphere at a, the rest on the one at b.
    for (int k = 0; k < 2 * rings; ++k) {
        const bool lower = k < rings;
        const double phi = lower ? -half_pi + half_pi * (k + 1) / rings : half_pi * (k - rings) / rings;
        const Eigen::Vector3d& c = lower ? a : b;
        const double ru = lower ? ru_a : ru_b, rv = lower ? rv_a : rv_b, rc = lower ? rc_a : rc_b;
        for (int s = 0; s < segments; ++s) {
            const double theta = 2 * std::numbers::pi * s / segments;
            const double cu = std::cos(phi) * std::cos(theta), cv = std::cos(phi) * std::sin(theta), cd = std::sin(phi);
            const Eigen::Vector3d n = (cu / ru * u + cv / rv * v + cd / rc * d).normalized();
            ring[static_cast<std::size_t>(s)] = mb.vertex(c + ru * cu * u + rv * cv * v + rc * cd * d, n);
        }
        for (std::size_t s = 0; s < ring.size(); ++s) {
            const std::size_t t = (s + 1) % ring.size();
            if (prev.empty()) {
                mb.triangle(south, ring[t], ring[s]);
            } else {
                mb.triangle(prev[s], prev[t], ring[t]);
                mb.triangle(prev[s], ring[t], ring[s]);
            }
        }
        prev = ring;
    }
    const std::uint32_t north = mb.vertex(b + rc_b * d, d);
    for (std::size_t s = 0; s < prev.size(); ++s) mb.triangle(north, prev[s], prev[(s + 1) % prev.size()]);
}

// Tapered box: 6 faces of 4 vertices each (flat normals).
void add_box(mesh_builder& mb, const joint_part& p) {
    Eigen::Vector3d a = p.a, b = p.b, d = b - a;
    double len = d.norm();
    if (len > 0) {
        d /= len;
    } else { // a cube around `a`
        d = Eigen::Vector3d::UnitY();
        len = std::max(p.radius_a, p.radius_b);
        a -= len * d;
        b = a + 2 * len * d;
    }
    Eigen::Vector3d u, v;
    frame_around(d, u, v);
    Eigen::Vector3d c[8];
    for (int i = 0; i < 4; ++i) {
        const double su = (i == 1 || i == 2) ? 1 : -1, sv = i >= 2 ? 1 : -1;
        c[i] = a + p.radius_a * (su * u + sv * v);
        c[4 + i] = b + p.radius_b * (su * u + sv * v);
    }
    const Eigen::Vector3d centre = (a + b) / 2;
    static constexpr int faces[6][4] = {{0, 1, 2, 3}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
    for (const auto& f : faces) {
        Eigen::Vector3d q[4] = {c[f[0]], c[f[1]], c[f[2]], c[f[3]]};
        Eigen::Vector3d n = (q[1] - q[0]).cross(q[2] - q[0]).normalized();
        if (n.dot((q[0] + q[2]) / 2 - centre) < 0) { // make the winding face outwards
            std::swap(q[1], q[3]);
            n = -n;
        }
        std::uint32_t id[4];
        for (int i = 0; i < 4; ++i) id[i] = mb.vertex(q[i], n);
        mb.triangle(id[0], id[1], id[2]);
        mb.triangle(id[0], id[2], id[3]);
    }
}

// --- the buffer ----------------------------------------------------------------

class model_writer {
public:
    explicit model_writer(tinygltf::Model& m) : m_(m) { m_.buffers.emplace_back(); }

    // A buffer view of `bytes`, 4-byte aligned (glTF's rule for vertex attributes).
    int view(const void* bytes, std::size_t size, int target) {
        auto& data = m_.buffers[0].data;
        data.resize((data.size() + 3) & ~std::size_t(3), 0);
        tinygltf::BufferView bv;
        bv.buffer = 0;
        bv.byteOffset = data.size();
        bv.byteLength = size;
        bv.target = target;
        const auto* p = static_cast<const unsigned char*>(bytes);
        data.insert(data.end(), p, p + size);
        m_.bufferViews.push_back(bv);
        return static_cast<int>(m_.bufferViews.size() - 1);
    }

    // A float accessor of `count` elements of `components` floats; min/max when asked
    // (required for POSITION and animation inputs).
    int floats(const std::vector<float>& v, int type, int components, int target, bool bounds) {
        tinygltf::Accessor a;
        a.bufferView = view(v.data(), v.size() * sizeof(float), target);
        a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
        a.type = type;
        a.count = v.size() / static_cast<std::size_t>(components);
        if (bounds && a.count > 0) {
            a.minValues.assign(static_cast<std::size_t>(components), std::numeric_limits<double>::infinity());
            a.maxValues.assign(static_cast<std::size_t>(components), -std::numeric_limits<double>::infinity());
            for (std::size_t i = 0; i < v.size(); ++i) {
                const std::size_t c = i % static_cast<std::size_t>(components);
                a.minValues[c] = std::min(a.minValues[c], double(v[i]));
                a.maxValues[c] = std::max(a.maxValues[c], double(v[i]));
            }
        }
        m_.accessors.push_back(a);
        return static_cast<int>(m_.accessors.size() - 1);
    }

    template <class T>
    int integers(const std::vector<T>& v, int component_type, int type, std::size_t count, int target) {
        tinygltf::Accessor a;
        a.bufferView = view(v.data(), v.size() * sizeof(T), target);
        a.componentType = component_type;
        a.type = type;
        a.count = count;
        m_.accessors.push_back(a);
        return static_cast<int>(m_.accessors.size() - 1);
    }

private:
    tinygltf::Model& m_;
};

std::vector<double> to_vector(const Eigen::Vector3d& t) { return {t.x(), t.y(), t.z()}; }
std::vector<double> to_vector(const Eigen::Quaterniond& q) { return {q.x(), q.y(), q.z(), q.w()}; }

// Bind-pose (rest) world transforms of every joint.
std::vector<Eigen::Isometry3d> rest_world(const animated_skeleton& s) {
    std::vector<Eigen::Isometry3d> w(s.joints.size());
    for (std::size_t j = 0; j < s.joints.size(); ++j) {
        Eigen::Isometry3d local = Eigen::Isometry3d::Identity();
        local.translation() = s.joints[j].rest_translation;
        local.linear() = s.joints[j].rest_rotation.normalized().toRotationMatrix();
        const int p = s.joints[j].parent;
        w[j] = p < 0 ? local : w[static_cast<std::size_t>(p)] * local;
    }
    return w;
}

void build_model(const animated_skeleton& s, const gltf_export_options& o, tinygltf::Model& model) {
    model_writer mw(model);
    const std::size_t nj = s.joints.size(), nf = s.frame_count();
    model.asset.version = "2.0";
    model.asset.generator = "silo";

    // Joint nodes: node j is joint j.
    for (std::size_t j = 0; j < nj; ++j) {
        const skeleton_joint& jt = s.joints[j];
        tinygltf::Node n;
        n.name = jt.name;
        if (!jt.rest_translation.isZero(0)) n.translation = to_vector(jt.rest_translation);
        const Eigen::Quaterniond q = jt.rest_rotation.normalized();
        if (!q.isApprox(Eigen::Quaterniond::Identity(), 0)) n.rotation = to_vector(q);
        model.nodes.push_back(n);
    }
    for (std::size_t j = 1; j < nj; ++j)
        model.nodes[static_cast<std::size_t>(s.joints[j].parent)].children.push_back(static_cast<int>(j));
    tinygltf::Scene scene;
    scene.name = o.scene_name;
    scene.nodes.push_back(0);

    // The skinned mesh (vertices in the bind pose, each bound to one joint).
    if (!s.parts.empty()) {
        const std::vector<Eigen::Isometry3d> bind = rest_world(s);
        mesh_data md;
        for (const joint_part& p : s.parts) {
            mesh_builder mb(md, bind[static_cast<std::size_t>(p.joint)], p.joint, p.color);
            if (p.shape == part_shape::box)
                add_box(mb, p);
            else
                add_capsule(mb, p, o.capsule_segments, o.capsule_rings);
        }
        const std::size_t nv = md.joints.size();
        tinygltf::Primitive prim;
        prim.mode = TINYGLTF_MODE_TRIANGLES;
        prim.attributes["POSITION"] = mw.floats(md.positions, TINYGLTF_TYPE_VEC3, 3, TINYGLTF_TARGET_ARRAY_BUFFER, true);
        prim.attributes["NORMAL"] = mw.floats(md.normals, TINYGLTF_TYPE_VEC3, 3, TINYGLTF_TARGET_ARRAY_BUFFER, false);
        prim.attributes["COLOR_0"] = mw.floats(md.colors, TINYGLTF_TYPE_VEC3, 3, TINYGLTF_TARGET_ARRAY_BUFFER, false);
        // Joint indices: 4 per vertex, the unused three 0 with weight 0.
        if (nj <= 256) {
            std::vector<std::uint8_t> jv(4 * nv, 0);
            for (std::size_t i = 0; i < nv; ++i) jv[4 * i] = static_cast<std::uint8_t>(md.joints[i]);
            prim.attributes["JOINTS_0"] = mw.integers(jv, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_TYPE_VEC4, nv,
                                                      TINYGLTF_TARGET_ARRAY_BUFFER);
        } else {
            std::vector<std::uint16_t> jv(4 * nv, 0);
            for (std::size_t i = 0; i < nv; ++i) jv[4 * i] = md.joints[i];
            prim.attributes["JOINTS_0"] = mw.integers(jv, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_VEC4,
                                                      nv, TINYGLTF_TARGET_ARRAY_BUFFER);
        }
        std::vector<float> weights(4 * nv, 0.0f);
        for (std::size_t i = 0; i < nv; ++i) weights[4 * i] = 1.0f;
        prim.attributes["WEIGHTS_0"] = mw.floats(weights, TINYGLTF_TYPE_VEC4, 4, TINYGLTF_TARGET_ARRAY_BUFFER, false);
        if (nv <= 65536) {
            std::vector<std::uint16_t> iv(md.indices.begin(), md.indices.end());
            prim.indices = mw.integers(iv, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_SCALAR, iv.size(),
                                       TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
        } else {
            prim.indices = mw.integers(md.indices, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR,
                                       md.indices.size(), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
        }
        tinygltf::Material mat;
        mat.name = "silo_figure";
        mat.pbrMetallicRoughness.metallicFactor = 0.0;
        mat.pbrMetallicRoughness.roughnessFactor = 0.7;
        model.materials.push_back(mat);
        prim.material = 0;
        tinygltf::Mesh mesh;
        mesh.name = "figure";
        mesh.primitives.push_back(prim);
        model.meshes.push_back(mesh);

        std::vector<float> ibm;
        ibm.reserve(16 * nj);
        for (std::size_t j = 0; j < nj; ++j) {
            Eigen::Matrix4d m = bind[j].inverse().matrix();
            m.row(3) << 0, 0, 0, 1; // exactly affine, as the validator demands
            for (int c = 0; c < 4; ++c)
                for (int r = 0; r < 4; ++r) ibm.push_back(static_cast<float>(m(r, c))); // column-major
        }
        tinygltf::Skin skin;
        skin.name = "skeleton";
        skin.inverseBindMatrices = mw.floats(ibm, TINYGLTF_TYPE_MAT4, 16, 0, false);
        skin.skeleton = 0;
        for (std::size_t j = 0; j < nj; ++j) skin.joints.push_back(static_cast<int>(j));
        model.skins.push_back(skin);

        // The skinned mesh node sits at the scene root with no transform of its own
        // (glTF ignores it; the validator warns about one).
        tinygltf::Node n;
        n.name = "figure";
        n.mesh = 0;
        n.skin = 0;
        model.nodes.push_back(n);
        scene.nodes.push_back(static_cast<int>(model.nodes.size() - 1));
    }
    model.scenes.push_back(scene);
    model.defaultScene = 0;

    // The animation: one shared time accessor, one sampler per channel.
    if (nf > 0) {
        std::vector<float> t(s.times.begin(), s.times.end());
        const int input = mw.floats(t, TINYGLTF_TYPE_SCALAR, 1, 0, true);
        tinygltf::Animation anim;
        anim.name = o.animation_name;
        auto add_channel = [&](std::size_t j, const char* path, int output) {
            tinygltf::AnimationSampler smp;
            smp.input = input;
            smp.output = output;
            smp.interpolation = "LINEAR";
            anim.samplers.push_back(smp);
            tinygltf::AnimationChannel ch;
            ch.sampler = static_cast<int>(anim.samplers.size() - 1);
            ch.target_node = static_cast<int>(j);
            ch.target_path = path;
            anim.channels.push_back(ch);
        };
        for (std::size_t j = 0; j < nj; ++j) {
            if (s.joints[j].animate_translation) {
                std::vector<float> out;
                out.reserve(3 * nf);
                for (std::size_t f = 0; f < nf; ++f)
                    for (int i = 0; i < 3; ++i) out.push_back(static_cast<float>(s.translation(f, j)[i]));
                add_channel(j, "translation", mw.floats(out, TINYGLTF_TYPE_VEC3, 3, 0, false));
            }
            if (s.joints[j].animate_rotation) {
                std::vector<float> out;
                out.reserve(4 * nf);
                Eigen::Quaterniond prev = Eigen::Quaterniond::Identity();
                for (std::size_t f = 0; f < nf; ++f) {
                    Eigen::Quaterniond q = s.rotation(f, j).normalized();
                    // q and -q are one rotation; keep neighbours in one hemisphere so that
                    // viewers interpolating componentwise take the short way.
                    if (f > 0 && q.dot(prev) < 0) q.coeffs() = -q.coeffs();
                    prev = q;
                    Eigen::Vector4f c = q.coeffs().cast<float>();
                    c /= c.norm(); // unit length in float, as the validator checks
                    out.insert(out.end(), {c.x(), c.y(), c.z(), c.w()});
                }
                add_channel(j, "rotation", mw.floats(out, TINYGLTF_TYPE_VEC4, 4, 0, false));
            }
        }
        if (!anim.channels.empty()) model.animations.push_back(anim);
    }
    if (model.buffers[0].data.empty()) model.buffers.clear();
    else model.buffers[0].data.resize((model.buffers[0].data.size() + 3) & ~std::size_t(3), 0);
}

// --- files ---------------------------------------------------------------------

std::string temp_name(const std::string& path) { return path + ".tmp-" + std::to_string(::getpid()); }

bool write_temp(const std::string& path, const void* data, std::size_t size, std::string& error) {
    const std::string tmp = temp_name(path);
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) {
        error = "cannot write " + path + ": " + std::strerror(errno);
        return false;
    }
    const bool written = std::fwrite(data, 1, size, f) == size;
    const int saved = errno;
    const bool closed = std::fclose(f) == 0;
    if (!written || !closed) {
        error = "cannot write " + path + ": " + std::strerror(written ? errno : saved);
        std::remove(tmp.c_str());
        return false;
    }
    return true;
}

bool commit_temp(const std::string& path, std::string& error) {
    const std::string tmp = temp_name(path);
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
        error = "cannot rename into " + path + ": " + std::strerror(errno);
        std::remove(tmp.c_str());
        return false;
    }
    return true;
}

// RFC 3986: a file name as a relative URI reference.
std::string uri_of_file_name(const std::string& name) {
    std::string out;
    for (unsigned char c : name) {
        const bool unreserved = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                                c == '-' || c == '.' || c == '_' || c == '~';
        if (unreserved) {
            out += static_cast<char>(c);
        } else {
            char buf[4];
            std::snprintf(buf, sizeof buf, "%%%02X", unsigned(c));
            out += buf;
        }
    }
    return out;
}

std::uint32_t read_u32(const std::vector<unsigned char>& b, std::size_t at) {
    return std::uint32_t(b[at]) | std::uint32_t(b[at + 1]) << 8 | std::uint32_t(b[at + 2]) << 16 |
           std::uint32_t(b[at + 3]) << 24;
}

// Which side of the body a joint name is on: 0 left, 1 right, 2 neither.
// Handles "LeftArm"/"RightArm", "LHipJoint" (cgspeed BVH), "lfemur" (CMU ASF).
int side_of(const std::string& name) {
    std::string low;
    for (unsigned char c : name) low += static_cast<char>(std::tolower(c));
    if (low.rfind("left", 0) == 0) return 0;
    if (low.rfind("right", 0) == 0) return 1;
    if (name.size() >= 2 && (name[0] == 'L' || name[0] == 'R') && std::isupper(static_cast<unsigned char>(name[1])))
        return name[0] == 'L' ? 0 : 1;
    static constexpr std::string_view asf_bones[] = {"hipjoint", "femur", "tibia", "foot",  "toes",    "clavicle",
                                                     "humerus",  "radius", "wrist", "hand", "fingers", "thumb"};
    if (low.size() >= 2 && (low[0] == 'l' || low[0] == 'r')) {
        const std::string_view rest = std::string_view(low).substr(1);
        for (std::string_view b : asf_bones)
            if (rest == b || rest.rfind(std::string(b) + "_", 0) == 0) return low[0] == 'l' ? 0 : 1;
    }
    if (low.rfind("endsite_", 0) == 0) return side_of(name.substr(8));
    return 2;
}

} // namespace

void animated_skeleton::resize_frames(std::size_t frames) {
    const std::size_t nj = joints.size();
    times.assign(frames, 0.0);
    rotations.resize(frames * nj);
    translations.resize(frames * nj);
    for (std::size_t f = 0; f < frames; ++f)
        for (std::size_t j = 0; j < nj; ++j) {
            rotation(f, j) = joints[j].rest_rotation;
            translation(f, j) = joints[j].rest_translation;
        }
}

std::string check_animated_skeleton(const animated_skeleton& s) {
    const std::size_t nj = s.joints.size(), nf = s.times.size();
    if (nj == 0) return "the skeleton has no joints";
    if (nj > 65535) return "more than 65535 joints (" + std::to_string(nj) + ")";
    for (std::size_t j = 0; j < nj; ++j) {
        const skeleton_joint& jt = s.joints[j];
        const std::string who = "joint " + std::to_string(j) + " ('" + jt.name + "')";
        if (j == 0 && jt.parent != -1) return who + ": joint 0 must be the root (parent -1)";
        if (j > 0 && (jt.parent < 0 || static_cast<std::size_t>(jt.parent) >= j))
            return who + ": parent " + std::to_string(jt.parent) + " is not an earlier joint (one root, parents first)";
        if (!finite(jt.rest_translation) || !finite(jt.rest_rotation) || jt.rest_rotation.norm() < 1e-12)
            return who + ": non-finite or zero rest transform";
    }
    if (s.rotations.size() != nf * nj || s.translations.size() != nf * nj)
        return "rotations and translations need frames x joints = " + std::to_string(nf) + " x " +
               std::to_string(nj) + " entries (resize_frames)";
    for (std::size_t f = 0; f < nf; ++f) {
        if (!std::isfinite(s.times[f]) || s.times[f] < 0) return "frame " + std::to_string(f) + ": bad time";
        if (f > 0 && !(static_cast<float>(s.times[f]) > static_cast<float>(s.times[f - 1])))
            return "frame " + std::to_string(f) + ": times must increase strictly (also as 32-bit floats)";
        for (std::size_t j = 0; j < nj; ++j) {
            if (s.joints[j].animate_rotation && (!finite(s.rotation(f, j)) || s.rotation(f, j).norm() < 1e-12))
                return "frame " + std::to_string(f) + ", joint '" + s.joints[j].name + "': bad rotation";
            if (s.joints[j].animate_translation && !finite(s.translation(f, j)))
                return "frame " + std::to_string(f) + ", joint '" + s.joints[j].name + "': bad translation";
        }
    }
    for (std::size_t i = 0; i < s.parts.size(); ++i) {
        const joint_part& p = s.parts[i];
        const std::string who = "part " + std::to_string(i);
        if (p.joint < 0 || static_cast<std::size_t>(p.joint) >= nj) return who + ": no joint " + std::to_string(p.joint);
        if (!finite(p.a) || !finite(p.b)) return who + ": non-finite end point";
        if (!(p.radius_a > 0) || !(p.radius_b > 0) || !std::isfinite(p.radius_a) || !std::isfinite(p.radius_b))
            return who + ": radii must be positive";
        if (!(p.radius_a_v >= 0) || !(p.radius_b_v >= 0) || !std::isfinite(p.radius_a_v) ||
            !std::isfinite(p.radius_b_v) || !finite(p.u))
            return who + ": elliptic radii must be finite and not negative, u finite";
        if (!p.color.allFinite() || p.color.minCoeff() < 0 || p.color.maxCoeff() > 1)
            return who + ": colour components must be in [0, 1]";
    }
    return {};
}

bool write_glb(const animated_skeleton& s, std::vector<unsigned char>& glb, std::string& error,
               const gltf_export_options& options) {
    if (std::string why = check_animated_skeleton(s); !why.empty()) {
        error = "cannot export: " + why;
        return false;
    }
    if (options.capsule_segments < 3 || options.capsule_rings < 1) {
        error = "cannot export: capsule_segments must be >= 3 and capsule_rings >= 1";
        return false;
    }
    tinygltf::Model model;
    build_model(s, options, model);
    if (!model.buffers.empty() && model.buffers[0].data.size() > 0xFFFF'0000u) {
        error = "cannot export: the binary data exceeds the 4 GB a GLB can hold";
        return false;
    }
    std::ostringstream out(std::ios::binary);
    tinygltf::TinyGLTF writer;
    if (!writer.WriteGltfSceneToStream(&model, out, false, true) || !out) {
        error = "cannot export: tinygltf failed to serialise the asset";
        return false;
    }
    const std::string bytes = out.str();
    glb.assign(bytes.begin(), bytes.end());
    return true;
}

bool export_gltf(const animated_skeleton& s, const std::string& path, std::string& error,
                 const gltf_export_options& options) {
    namespace fs = std::filesystem;
    std::vector<unsigned char> glb;
    if (!write_glb(s, glb, error, options)) return false;
    if (const fs::path parent = fs::path(path).parent_path(); !parent.empty() && !fs::is_directory(parent)) {
        error = "cannot write " + path + ": folder " + parent.string() + " does not exist";
        return false;
    }
    if (options.container == gltf_container::glb) return write_temp(path, glb.data(), glb.size(), error) && commit_temp(path, error);

    // .gltf + .bin: the GLB's JSON chunk (bytes 20..) with the buffer's uri added,
    // and its BIN chunk (if any) as the .bin.
    const std::uint32_t json_length = read_u32(glb, 12);
    nlohmann::json doc = nlohmann::json::parse(glb.begin() + 20, glb.begin() + 20 + json_length, nullptr, false);
    if (doc.is_discarded()) {
        error = "cannot export: tinygltf wrote unreadable JSON";
        return false;
    }
    const std::size_t bin_at = 20 + json_length;
    const bool has_bin = glb.size() >= bin_at + 8;
    const fs::path gltf_path(path);
    const std::string bin_path = fs::path(gltf_path).replace_extension(".bin").string();
    if (has_bin) {
        if (bin_path == path) {
            error = "cannot write " + path + ": the .gltf must not be named .bin";
            return false;
        }
        doc["buffers"][0]["uri"] = uri_of_file_name(fs::path(bin_path).filename().string());
    }
    const std::string text = doc.dump(2) + "\n";
    if (has_bin) {
        // The .bin holds buffer 0 exactly (byteLength bytes; the GLB chunk's padding is dropped).
        const std::size_t size = doc["buffers"][0]["byteLength"].get<std::size_t>();
        if (!write_temp(bin_path, glb.data() + bin_at + 8, size, error)) return false;
    }
    if (!write_temp(path, text.data(), text.size(), error)) {
        if (has_bin) std::remove(temp_name(bin_path).c_str());
        return false;
    }
    // Both complete: move the .bin first, so a .gltf is never there without its data.
    if (has_bin && !commit_temp(bin_path, error)) {
        std::remove(temp_name(path).c_str());
        return false;
    }
    if (!commit_temp(path, error)) {
        if (has_bin) std::remove(bin_path.c_str());
        return false;
    }
    return true;
}

double motion_export_scale(const motion& m, const motion_gltf_options& options) noexcept {
    if (options.scale > 0) return options.scale;
    return m.meters_per_unit > 0 ? m.meters_per_unit : 1.0;
}

bool motion_to_animated_skeleton(const motion& m, animated_skeleton& out, std::string& error,
                                 const motion_gltf_options& options) {
    const std::size_t nj = m.joints.size();
    const std::string name = m.source.empty() ? std::string("the motion") : m.source;
    if (nj == 0 || m.frame_count == 0) {
        error = name + ": no joints or no frames to export";
        return false;
    }
    if (m.values.size() != m.frame_count * m.channel_count) {
        error = name + ": frame values do not match frames x channels";
        return false;
    }
    for (std::size_t j = 0; j < nj; ++j) {
        const int p = m.joints[j].parent;
        if ((j == 0) != (p < 0) || (j > 0 && static_cast<std::size_t>(p) >= j)) {
            error = name + ": joint '" + m.joints[j].name + "': glTF export needs one root (joint 0) and parents first";
            return false;
        }
    }
    if (options.every == 0) {
        error = "every must be at least 1";
        return false;
    }
    if (m.frame_count > 1 && !(m.frame_time > 0)) {
        error = name + ": frame time must be positive";
        return false;
    }
    if (!std::isfinite(options.scale) || options.scale < 0 || !std::isfinite(options.bone_radius) ||
        options.bone_radius < 0) {
        error = "scale and bone radius must be finite and not negative";
        return false;
    }
    const double scale = motion_export_scale(m, options);

    animated_skeleton s;
    s.joints.resize(nj);
    for (std::size_t j = 0; j < nj; ++j) {
        const joint& jt = m.joints[j];
        skeleton_joint& o = s.joints[j];
        o.name = jt.name;
        o.parent = jt.parent;
        o.animate_rotation = o.animate_translation = false;
        for (channel_type c : jt.channels) (is_rotation(c) ? o.animate_rotation : o.animate_translation) = true;
    }
    const std::size_t frames = (m.frame_count + options.every - 1) / options.every;
    s.resize_frames(frames);
    // Local transforms from the motion's own forward kinematics (world_parent^-1 *
    // world), so the export follows every rule of motion.hpp by construction.
    std::vector<Eigen::Isometry3d> world(nj);
    for (std::size_t k = 0; k < frames; ++k) {
        const std::size_t f = k * options.every;
        forward_kinematics(m, f, world);
        s.times[k] = static_cast<double>(f) * m.frame_time;
        for (std::size_t j = 0; j < nj; ++j) {
            const int p = m.joints[j].parent;
            const Eigen::Isometry3d local = p < 0 ? world[j] : world[static_cast<std::size_t>(p)].inverse() * world[j];
            s.rotation(k, j) = Eigen::Quaterniond(local.linear()).normalized();
            s.translation(k, j) = local.translation() * scale;
        }
    }
    // Rest (bind) pose: the skeleton's zero pose where it is animated, the constant
    // local transform elsewhere; the root stands where frame 0 puts it.
    for (std::size_t j = 0; j < nj; ++j) {
        skeleton_joint& o = s.joints[j];
        const bool root = j == 0;
        o.rest_translation = s.translation(0, j);
        o.rest_rotation = o.animate_rotation ? Eigen::Quaterniond::Identity() : s.rotation(0, j);
        if (!root && o.animate_translation) {
            // Zero channels: the OFFSET alone.
            o.rest_translation = m.joints[j].offset * scale;
        }
    }
    if (options.bones) {
        // Figure size: the extent of the rest pose.
        std::vector<Eigen::Vector3d> rest(nj);
        Eigen::AlignedBox3d box;
        for (std::size_t j = 0; j < nj; ++j) {
            const int p = s.joints[j].parent;
            rest[j] = p < 0 ? Eigen::Vector3d::Zero()
                            : Eigen::Vector3d(rest[static_cast<std::size_t>(p)] + s.joints[j].rest_translation);
            box.extend(rest[j]);
        }
        const double size = box.diagonal().norm() > 0 ? box.diagonal().norm() : 1.0;
        for (std::size_t c = 1; c < nj; ++c) {
            const int j = s.joints[c].parent;
            const Eigen::Vector3d tip = s.joints[c].rest_translation;
            const double len = tip.norm();
            if (len < 1e-6 * size) continue; // zero-length bones (e.g. cgspeed's LHipJoint) show nothing
            joint_part part;
            part.joint = j;
            part.b = tip;
            const std::string& jname = m.joints[static_cast<std::size_t>(j)].name;
            const int side = side_of(jname);
            // Limbs: thick enough to read as limbs, never fatter than a torso.  The
            // midline (spine, head) is made of short bones, so it gets a trunk's
            // width from the figure size instead (a thinner neck).
            double r = std::min(0.16 * len, 0.035 * size);
            if (side == 2) {
                std::string low;
                for (unsigned char ch : jname) low += static_cast<char>(std::tolower(ch));
                r = (low.find("neck") != std::string::npos ? 0.02 : 0.04) * size;
            }
            part.radius_a = options.bone_radius > 0 ? options.bone_radius * scale : r;
            part.radius_b = 0.8 * part.radius_a;
            part.color = side == 0 ? Eigen::Vector3f(0.25f, 0.42f, 0.85f)
                       : side == 1 ? Eigen::Vector3f(0.85f, 0.33f, 0.25f)
                                   : Eigen::Vector3f(0.80f, 0.80f, 0.76f);
            s.parts.push_back(part);
        }
    }
    if (std::string why = check_animated_skeleton(s); !why.empty()) {
        error = name + ": " + why;
        return false;
    }
    out = std::move(s);
    return true;
}

bool export_motion_gltf(const motion& m, const std::string& path, std::string& error,
                        const motion_gltf_options& options) {
    animated_skeleton s;
    if (!motion_to_animated_skeleton(m, s, error, options)) return false;
    return export_gltf(s, path, error, options.gltf);
}

} // namespace silo::io
