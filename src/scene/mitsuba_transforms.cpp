// Mitsuba <transform> elements (translate, scale, rotate, matrix, lookat) and matrix helpers.
#include <cmath>
#include <string>
#include <vector>

#include "scene/mitsuba_internal.h"

namespace rl::mitsuba {
namespace {

Mat4 fromColumns(Vec3 x, Vec3 y, Vec3 z, Vec3 t) {
    Mat4 m;
    for (int r = 0; r < 3; ++r) {
        m.m[r][0] = x[r], m.m[r][1] = y[r], m.m[r][2] = z[r], m.m[r][3] = t[r];
    }
    return m;
}

}  // namespace

Mat4 Document::getTransform(Node n, const char* name) const {
    Node t = prop(n, name);
    if (!t) return Mat4();
    if (std::string(t.name()) != "transform") fail(t, std::string("'") + name + "' must be a <transform>");
    Mat4 m;
    for (Node op : t.children()) {
        if (op.type() != pugi::node_element) continue;
        m = transformOp(op) * m;
    }
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j)
            if (!std::isfinite(m.m[i][j])) fail(t, "non-finite transform");
    return m;
}

Mat4 Document::transformOp(Node op) const {
    std::string tag = op.name();
    Mat4 m;
    auto axes = [&](float def) {
        if (op.attribute("value")) {
            std::vector<float> v = parseList(op, op.attribute("value").value(), tag);
            if (v.size() == 1 && tag == "scale") return Vec3(v[0]);
            if (v.size() != 3) fail(op, "expected 3 numbers in <" + tag + "> value");
            return Vec3(v[0], v[1], v[2]);
        }
        Vec3 v(def);
        const char* names[3] = {"x", "y", "z"};
        for (int i = 0; i < 3; ++i)
            if (op.attribute(names[i])) v[i] = parseNumber(op, op.attribute(names[i]).value(), names[i]);
        return v;
    };
    if (tag == "translate") {
        Vec3 t = axes(0.f);
        m.m[0][3] = t.x, m.m[1][3] = t.y, m.m[2][3] = t.z;
    } else if (tag == "scale") {
        Vec3 s = axes(1.f);
        m.m[0][0] = s.x, m.m[1][1] = s.y, m.m[2][2] = s.z;
    } else if (tag == "rotate") {
        Vec3 axis = axes(0.f);
        if (!(lengthSquared(axis) > 0.f)) fail(op, "rotation axis is zero");
        m = axisRotation(axis, parseNumber(op, op.attribute("angle").value(), "'angle'"));
    } else if (tag == "matrix") {
        std::vector<float> v = parseList(op, op.attribute("value").value(), "matrix");
        if (v.size() == 16) {
            for (int i = 0; i < 16; ++i) m.m[i / 4][i % 4] = v[i];
        } else if (v.size() == 9) {
            for (int i = 0; i < 9; ++i) m.m[i / 3][i % 3] = v[i];
        } else {
            fail(op, "matrix needs 16 (or 9) values, got " + std::to_string(v.size()));
        }
        if (m.m[3][0] != 0.f || m.m[3][1] != 0.f || m.m[3][2] != 0.f || m.m[3][3] != 1.f)
            fail(op, "projective matrices are not supported (last row must be 0 0 0 1)");
    } else if (tag == "lookat") {
        Vec3 o = parseVec3(op, op.attribute("origin").value(), "'origin'");
        Vec3 target = parseVec3(op, op.attribute("target").value(), "'target'");
        Vec3 d = target - o;
        if (!(lengthSquared(d) > 0.f)) fail(op, "lookat origin equals target");
        d = normalize(d);
        Vec3 up = op.attribute("up") ? parseVec3(op, op.attribute("up").value(), "'up'") : Frame(d).x;
        Vec3 left = cross(up, d);
        if (!(lengthSquared(left) > 0.f)) fail(op, "lookat up is parallel to the view direction");
        left = normalize(left);
        m = fromColumns(left, cross(d, left), d, o);
    } else {
        warnAt(op, "unsupported transform <" + tag + "> ignored");
    }
    return m;
}

Frame inverseRotationFrame(const Mat4& m) {
    Vec3 c0 = column(m, 0), c1 = column(m, 1), c2 = column(m, 2);
    float det = dot(c0, cross(c1, c2));
    Frame f;
    if (!(fabsf(det) > 1e-12f)) return f;
    // Rows of the inverse are the cross products of the columns over det.
    Vec3 r0 = cross(c1, c2) / det, r1 = cross(c2, c0) / det, r2 = cross(c0, c1) / det;
    f.x = normalize(r0);
    f.y = normalize(r1 - f.x * dot(r1, f.x));
    f.z = r2 - f.x * dot(r2, f.x) - f.y * dot(r2, f.y);
    f.z = normalize(f.z);
    return f;
}

}  // namespace rl::mitsuba
