// make_character: writes pdmkit's default character, a rigged low-poly human with a walk and an
// idle clip, as glTF 2.0 binary (.glb). Run at build time; the output lives in the build tree.
// The asset is made entirely by this program (CC0, see docs/renderer.md).
//
// Rig (metres, Y up, facing +Z, left = +X): hips, spine, chest, neck, head, upperarm/lowerarm,
// upperleg/lowerleg/foot (each _l/_r) and a toe_l/toe_r end node that marks the foot's forward
// direction. Walk: one stride cycle of 1 s, legs driven by two-bone IK so the ankle moves
// backwards at constant speed while on the ground (stance = 60 % of the cycle, sweep 0.62 m:
// stride 1.03 m per cycle), so the renderer's stride estimate (sweep / 0.6) matches exactly.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace {

constexpr double kPi = 3.14159265358979323846;

struct V3 {
  double x = 0, y = 0, z = 0;
};
V3 operator+(V3 a, V3 b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
V3 operator-(V3 a, V3 b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
V3 operator*(V3 a, double s) {
  return {a.x * s, a.y * s, a.z * s};
}
double length(V3 a) {
  return std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z);
}
V3 normalized(V3 a) {
  return a * (1.0 / length(a));
}

struct Quat {
  double x = 0, y = 0, z = 0, w = 1;
};
Quat axis_angle(V3 axis, double angle_rad) {
  const double s = std::sin(angle_rad / 2);
  return {axis.x * s, axis.y * s, axis.z * s, std::cos(angle_rad / 2)};
}
Quat operator*(Quat a, Quat b) {
  return {
      a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y, a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
      a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w, a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z};
}

struct Bone {
  std::string name;
  int parent;
  V3 joint;  // global joint position in the bind pose
};

enum BoneId {
  kHips,
  kSpine,
  kChest,
  kNeck,
  kHead,
  kUpperArmL,
  kLowerArmL,
  kUpperArmR,
  kLowerArmR,
  kUpperLegL,
  kLowerLegL,
  kFootL,
  kToeL,
  kUpperLegR,
  kLowerLegR,
  kFootR,
  kToeR,
  kBoneCount
};

constexpr double kHipX = 0.10, kHipY = 0.92, kKneeY = 0.50, kAnkleY = 0.08;
constexpr double kThigh = kHipY - kKneeY, kShin = kKneeY - kAnkleY;
constexpr double kShoulderX = 0.23, kShoulderY = 1.45, kElbowY = 1.17;

std::vector<Bone> make_bones() {
  std::vector<Bone> b(kBoneCount);
  b[kHips] = {"hips", -1, {0, 0.95, 0}};
  b[kSpine] = {"spine", kHips, {0, 1.05, 0}};
  b[kChest] = {"chest", kSpine, {0, 1.25, 0}};
  b[kNeck] = {"neck", kChest, {0, 1.50, 0}};
  b[kHead] = {"head", kNeck, {0, 1.58, 0}};
  b[kUpperArmL] = {"upperarm_l", kChest, {kShoulderX, kShoulderY, 0}};
  b[kLowerArmL] = {"lowerarm_l", kUpperArmL, {kShoulderX, kElbowY, 0}};
  b[kUpperArmR] = {"upperarm_r", kChest, {-kShoulderX, kShoulderY, 0}};
  b[kLowerArmR] = {"lowerarm_r", kUpperArmR, {-kShoulderX, kElbowY, 0}};
  b[kUpperLegL] = {"upperleg_l", kHips, {kHipX, kHipY, 0}};
  b[kLowerLegL] = {"lowerleg_l", kUpperLegL, {kHipX, kKneeY, 0}};
  b[kFootL] = {"foot_l", kLowerLegL, {kHipX, kAnkleY, 0}};
  b[kToeL] = {"toe_l", kFootL, {kHipX, 0.03, 0.17}};
  b[kUpperLegR] = {"upperleg_r", kHips, {-kHipX, kHipY, 0}};
  b[kLowerLegR] = {"lowerleg_r", kUpperLegR, {-kHipX, kKneeY, 0}};
  b[kFootR] = {"foot_r", kLowerLegR, {-kHipX, kAnkleY, 0}};
  b[kToeR] = {"toe_r", kFootR, {-kHipX, 0.03, 0.17}};
  return b;
}

// One glTF primitive (one material) under construction.
struct Part {
  std::string material;
  std::vector<float> positions, normals, weights;
  std::vector<std::uint16_t> joints, indices;

  std::uint16_t vertex(V3 p, V3 n, std::array<int, 2> bones, double w0) {
    const auto index = static_cast<std::uint16_t>(positions.size() / 3);
    for (double c : {p.x, p.y, p.z})
      positions.push_back(static_cast<float>(c));
    for (double c : {n.x, n.y, n.z})
      normals.push_back(static_cast<float>(c));
    joints.insert(joints.end(), {static_cast<std::uint16_t>(bones[0]),
                                 static_cast<std::uint16_t>(bones[1]), 0, 0});
    weights.insert(weights.end(), {static_cast<float>(w0), static_cast<float>(1 - w0), 0.F, 0.F});
    return index;
  }
  void triangle(std::uint16_t a, std::uint16_t b, std::uint16_t c) {
    indices.insert(indices.end(), {a, b, c});
  }
};

// A vertical elliptic prism from y0 to y1 around (cx, cz), rings skinned to `bone`; the bottom
// (or top) ring blends with `blend_bone` so joints bend smoothly. Normals point outwards.
struct Ring {
  double y, rx, rz;
  int bone, blend_bone;
  double weight;  // weight of `bone`
};

void add_prism(Part& part, double cx, double cz, const std::vector<Ring>& rings, int sides,
               bool cap_bottom, bool cap_top) {
  std::vector<std::vector<std::uint16_t>> ids;
  for (const Ring& r : rings) {
    std::vector<std::uint16_t> row;
    for (int s = 0; s < sides; ++s) {
      const double a = 2 * kPi * s / sides;
      const V3 p{cx + r.rx * std::sin(a), r.y, cz + r.rz * std::cos(a)};
      const V3 n = normalized({std::sin(a) / r.rx, 0, std::cos(a) / r.rz});
      row.push_back(part.vertex(p, n, {r.bone, r.blend_bone}, r.weight));
    }
    ids.push_back(row);
  }
  for (std::size_t k = 0; k + 1 < ids.size(); ++k)
    for (int s = 0; s < sides; ++s) {
      const int t = (s + 1) % sides;
      // rings go downwards (k+1 below k) or upwards; pick winding so faces point outwards
      const bool down = rings[k + 1].y < rings[k].y;
      if (down) {
        part.triangle(ids[k][s], ids[k + 1][s], ids[k + 1][t]);
        part.triangle(ids[k][s], ids[k + 1][t], ids[k][t]);
      } else {
        part.triangle(ids[k][s], ids[k][t], ids[k + 1][t]);
        part.triangle(ids[k][s], ids[k + 1][t], ids[k + 1][s]);
      }
    }
  auto cap = [&](const Ring& r, bool facing_up) {
    std::vector<std::uint16_t> row;
    for (int s = 0; s < sides; ++s) {
      const double a = 2 * kPi * s / sides;
      row.push_back(part.vertex({cx + r.rx * std::sin(a), r.y, cz + r.rz * std::cos(a)},
                                {0, facing_up ? 1.0 : -1.0, 0}, {r.bone, r.blend_bone}, r.weight));
    }
    for (int s = 1; s + 1 < sides; ++s) {
      if (facing_up)
        part.triangle(row[0], row[s], row[s + 1]);
      else
        part.triangle(row[0], row[s + 1], row[s]);
    }
  };
  const Ring& lo = rings.front().y < rings.back().y ? rings.front() : rings.back();
  const Ring& hi = rings.front().y < rings.back().y ? rings.back() : rings.front();
  if (cap_bottom) cap(lo, false);
  if (cap_top) cap(hi, true);
}

// Axis-aligned box skinned to one bone (feet).
void add_box(Part& part, V3 lo, V3 hi, int bone) {
  const V3 n[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (const V3& nn : n) {
    // two tangent axes u, v with u x v = n
    const V3 u = std::abs(nn.y) > 0.5 ? V3{0, 0, 1} : V3{0, 1, 0};
    const V3 v{nn.y * u.z - nn.z * u.y, nn.z * u.x - nn.x * u.z, nn.x * u.y - nn.y * u.x};
    const V3 c = (lo + hi) * 0.5;
    const V3 h = (hi - lo) * 0.5;
    auto corner = [&](double su, double sv) {
      const V3 d = nn + u * su + v * sv;
      return V3{c.x + d.x * h.x, c.y + d.y * h.y, c.z + d.z * h.z};
    };
    const auto a = part.vertex(corner(-1, -1), nn, {bone, bone}, 1);
    const auto b = part.vertex(corner(1, -1), nn, {bone, bone}, 1);
    const auto cc = part.vertex(corner(1, 1), nn, {bone, bone}, 1);
    const auto d = part.vertex(corner(-1, 1), nn, {bone, bone}, 1);
    // corner(su, sv) walks u then v; (u, v, n) is right-handed so this is counter-clockwise
    part.triangle(a, b, cc);
    part.triangle(a, cc, d);
  }
}

// Ellipsoid head skinned to the head bone.
void add_head(Part& part, V3 centre, V3 radii, int bone) {
  constexpr int kSlices = 10, kStacks = 7;
  std::vector<std::vector<std::uint16_t>> ids;
  for (int i = 0; i <= kStacks; ++i) {
    const double phi = kPi * i / kStacks;  // 0 = top
    std::vector<std::uint16_t> row;
    for (int s = 0; s < kSlices; ++s) {
      const double a = 2 * kPi * s / kSlices;
      const V3 unit{std::sin(phi) * std::sin(a), std::cos(phi), std::sin(phi) * std::cos(a)};
      const V3 p{centre.x + unit.x * radii.x, centre.y + unit.y * radii.y,
                 centre.z + unit.z * radii.z};
      const V3 n = normalized({unit.x / radii.x, unit.y / radii.y, unit.z / radii.z});
      row.push_back(part.vertex(p, n, {bone, bone}, 1));
      if (i == 0 || i == kStacks) break;  // poles are single vertices
    }
    ids.push_back(row);
  }
  for (int i = 0; i < kStacks; ++i)
    for (int s = 0; s < kSlices; ++s) {
      const int t = (s + 1) % kSlices;
      if (i == 0) {
        part.triangle(ids[0][0], ids[1][s], ids[1][t]);
      } else if (i == kStacks - 1) {
        part.triangle(ids[i][s], ids[i + 1][0], ids[i][t]);
      } else {
        part.triangle(ids[i][s], ids[i + 1][s], ids[i + 1][t]);
        part.triangle(ids[i][s], ids[i + 1][t], ids[i][t]);
      }
    }
}

std::vector<Part> make_parts() {
  Part shirt, trousers, skin, shoes;
  shirt.material = "shirt";
  trousers.material = "trousers";
  skin.material = "skin";
  shoes.material = "shoes";
  // torso: hips (trousers), spine + chest (shirt)
  add_prism(trousers, 0, 0,
            {{1.06, 0.165, 0.105, kSpine, kHips, 0.5}, {0.86, 0.175, 0.11, kHips, kHips, 1}}, 10,
            true, false);
  add_prism(shirt, 0, 0,
            {{1.03, 0.165, 0.105, kSpine, kHips, 0.5},
             {1.25, 0.17, 0.11, kChest, kSpine, 0.5},
             {1.50, 0.19, 0.115, kChest, kChest, 1}},
            10, false, true);
  // neck and head
  add_prism(skin, 0, 0,
            {{1.47, 0.05, 0.05, kNeck, kChest, 0.5}, {1.62, 0.05, 0.05, kNeck, kHead, 0.5}}, 8,
            false, false);
  add_head(skin, {0, 1.665, 0.01}, {0.09, 0.11, 0.10}, kHead);
  for (int side = 0; side < 2; ++side) {
    const double sx = side == 0 ? 1.0 : -1.0;
    const int upper_arm = side == 0 ? kUpperArmL : kUpperArmR;
    const int lower_arm = side == 0 ? kLowerArmL : kLowerArmR;
    const int upper_leg = side == 0 ? kUpperLegL : kUpperLegR;
    const int lower_leg = side == 0 ? kLowerLegL : kLowerLegR;
    const int foot = side == 0 ? kFootL : kFootR;
    add_prism(shirt, sx * kShoulderX, 0,
              {{kShoulderY + 0.04, 0.055, 0.055, upper_arm, kChest, 0.6},
               {kElbowY, 0.05, 0.05, upper_arm, lower_arm, 0.5}},
              8, false, true);
    add_prism(skin, sx * kShoulderX, 0,
              {{kElbowY, 0.045, 0.045, lower_arm, upper_arm, 0.5},
               {0.86, 0.04, 0.04, lower_arm, lower_arm, 1}},
              8, true, false);
    add_prism(trousers, sx * kHipX, 0,
              {{kHipY, 0.085, 0.085, upper_leg, kHips, 0.6},
               {kKneeY, 0.06, 0.06, upper_leg, lower_leg, 0.5}},
              8, false, false);
    add_prism(trousers, sx * kHipX, 0,
              {{kKneeY, 0.06, 0.06, lower_leg, upper_leg, 0.5},
               {kAnkleY + 0.02, 0.045, 0.045, lower_leg, foot, 0.5}},
              8, true, false);
    add_box(shoes, {sx * kHipX - 0.05, 0.0, -0.05}, {sx * kHipX + 0.05, 0.10, 0.19}, foot);
  }
  return {shirt, trousers, skin, shoes};
}

// ---- animation -------------------------------------------------------------------------------

struct Track {
  int bone;
  bool translation;
  std::vector<float> values;  // vec3 or vec4 per key
};

struct Clip {
  std::string name;
  std::vector<float> times;
  std::vector<Track> tracks;
};

constexpr double kCycleS = 1.0, kDuty = 0.6, kSweepM = 0.62;
// The stance leg stays almost straight (97.5 % of its length): that sets the hips' height and
// gives the body its natural rise at mid-stance.
constexpr double kStanceExtension = 0.975;

// Ankle position (y, z) relative to the body for foot phase p in [0, 1): stance moves the ankle
// backwards at constant speed on the ground; swing lifts it and brings it forward smoothly.
std::array<double, 2> ankle_target(double p) {
  if (p < kDuty) return {kAnkleY, kSweepM / 2 - kSweepM * (p / kDuty)};
  const double u = (p - kDuty) / (1 - kDuty);
  const double s = u * u * (3 - 2 * u);
  return {kAnkleY + 0.11 * std::sin(kPi * u), -kSweepM / 2 + kSweepM * s};
}

// Two-bone IK in the sagittal plane. Returns rotations about +X of the thigh (relative to
// hips), shin (relative to thigh) and foot (relative to shin, keeping the foot level).
std::array<double, 3> leg_ik(double hip_y, std::array<double, 2> ankle) {
  const double dy = ankle[0] - hip_y, dz = ankle[1];
  double dist = std::sqrt(dy * dy + dz * dz);
  dist = std::min(dist, 0.999 * (kThigh + kShin));
  // Rotation by angle t about +X takes (0,-1,0) to (0,-cos t,-sin t), so direction (y, z)
  // has angle atan2(-z, -y).
  const double line = std::atan2(-dz, -dy);
  const double cos_a = (kThigh * kThigh + dist * dist - kShin * kShin) / (2 * kThigh * dist);
  const double alpha = std::acos(std::clamp(cos_a, -1.0, 1.0));
  const double thigh = line - alpha;  // knee bends forwards (+Z)
  const double ky = hip_y - kThigh * std::cos(thigh), kz = -kThigh * std::sin(thigh);
  const double shin = std::atan2(-(ankle[1] - kz), -(ankle[0] - ky));
  return {thigh, shin - thigh, -shin};
}

void push_quat(Track& t, Quat q) {
  for (double c : {q.x, q.y, q.z, q.w})
    t.values.push_back(static_cast<float>(c));
}
void push_v3(Track& t, V3 v) {
  for (double c : {v.x, v.y, v.z})
    t.values.push_back(static_cast<float>(c));
}

Clip make_walk(const std::vector<Bone>& bones) {
  constexpr int kKeys = 30;
  Clip clip;
  clip.name = "walk";
  const V3 ax{1, 0, 0}, ay{0, 1, 0}, az{0, 0, 1};
  std::vector<Track> tracks;
  tracks.push_back({kHips, true, {}});
  for (int b : {kHips, kSpine, kChest, kUpperArmL, kLowerArmL, kUpperArmR, kLowerArmR, kUpperLegL,
                kLowerLegL, kFootL, kUpperLegR, kLowerLegR, kFootR})
    tracks.push_back({b, false, {}});
  auto track = [&](int bone, bool translation) -> Track& {
    for (Track& t : tracks)
      if (t.bone == bone && t.translation == translation) return t;
    std::abort();
  };
  for (int k = 0; k <= kKeys; ++k) {
    const double phase = static_cast<double>(k) / kKeys;  // last key repeats the first
    clip.times.push_back(static_cast<float>(phase * kCycleS));
    double hip_joint_y = 1e9;
    for (int side = 0; side < 2; ++side) {
      const double p = std::fmod(phase + side * 0.5, 1.0);
      if (p >= kDuty) continue;
      const double reach = kStanceExtension * (kThigh + kShin), z = ankle_target(p)[1];
      hip_joint_y = std::min(hip_joint_y, kAnkleY + std::sqrt(reach * reach - z * z));
    }
    const double hips_y = hip_joint_y + (bones[kHips].joint.y - kHipY);
    push_v3(track(kHips, true), {0, hips_y, 0});
    const double swing = std::sin(2 * kPi * (phase - kDuty / 2));  // +1 when left leg is back
    push_quat(track(kHips, false), axis_angle(ay, 0.06 * swing));
    push_quat(track(kSpine, false), axis_angle(ax, 0.05));
    push_quat(track(kChest, false), axis_angle(ay, -0.10 * swing));
    for (int side = 0; side < 2; ++side) {
      const double p = std::fmod(phase + side * 0.5, 1.0);
      const auto ik = leg_ik(hip_joint_y, ankle_target(p));
      const int base = side == 0 ? kUpperLegL : kUpperLegR;
      // Undo the hips' yaw so the legs stay in the walking plane.
      push_quat(track(base, false), axis_angle(ay, -0.06 * swing) * axis_angle(ax, ik[0]));
      push_quat(track(base + 1, false), axis_angle(ax, ik[1]));
      push_quat(track(base + 2, false), axis_angle(ax, ik[2]));
      // arms swing against the same-side leg; rotation about -X moves the hand forwards
      const double arm_swing = (side == 0 ? 1.0 : -1.0) * swing;
      const double out = side == 0 ? -0.10 : 0.10;
      push_quat(track(side == 0 ? kUpperArmL : kUpperArmR, false),
                axis_angle(az, -out) * axis_angle(ax, -0.38 * arm_swing));
      push_quat(track(side == 0 ? kLowerArmL : kLowerArmR, false),
                axis_angle(ax, -0.35 - 0.15 * std::max(0.0, arm_swing)));
    }
  }
  clip.tracks = std::move(tracks);
  return clip;
}

Clip make_idle(const std::vector<Bone>& bones) {
  constexpr int kKeys = 24;
  constexpr double kPeriodS = 3.0;
  Clip clip;
  clip.name = "idle";
  const V3 ax{1, 0, 0}, az{0, 0, 1};
  std::vector<Track> tracks{{kHips, true, {}},       {kChest, false, {}},
                            {kUpperArmL, false, {}}, {kUpperArmR, false, {}},
                            {kLowerArmL, false, {}}, {kLowerArmR, false, {}},
                            {kHead, false, {}}};
  for (int k = 0; k <= kKeys; ++k) {
    const double u = static_cast<double>(k) / kKeys;
    const double breath = std::sin(2 * kPi * u);
    clip.times.push_back(static_cast<float>(u * kPeriodS));
    push_v3(tracks[0], {0, bones[kHips].joint.y - 0.004 + 0.004 * breath, 0});
    push_quat(tracks[1], axis_angle(ax, -0.02 * breath));
    push_quat(tracks[2], axis_angle(az, 0.10 + 0.01 * breath));
    push_quat(tracks[3], axis_angle(az, -0.10 - 0.01 * breath));
    push_quat(tracks[4], axis_angle(ax, -0.15));
    push_quat(tracks[5], axis_angle(ax, -0.15));
    push_quat(tracks[6], axis_angle(az, 0.04 * std::sin(2 * kPi * u + 1.0)));
  }
  clip.tracks = std::move(tracks);
  return clip;
}

// ---- glTF writer ---------------------------------------------------------------------------

class GltfBuilder {
 public:
  nlohmann::json json = {{"asset",
                          {{"version", "2.0"},
                           {"generator", "pdmkit make_character"},
                           {"copyright", "CC0 1.0, made by the pdmkit project"}}}};
  std::vector<std::uint8_t> bin;

  // Appends raw bytes as a buffer view + accessor; returns the accessor index.
  template <class T>
  int accessor(const std::vector<T>& data, int component_type, const char* type, int components,
               bool with_bounds, int target = 0) {
    while (bin.size() % 4 != 0)
      bin.push_back(0);
    const std::size_t offset = bin.size();
    bin.resize(offset + data.size() * sizeof(T));
    std::memcpy(bin.data() + offset, data.data(), data.size() * sizeof(T));
    nlohmann::json view = {
        {"buffer", 0}, {"byteOffset", offset}, {"byteLength", data.size() * sizeof(T)}};
    if (target != 0) view["target"] = target;
    json["bufferViews"].push_back(view);
    nlohmann::json acc = {{"bufferView", json["bufferViews"].size() - 1},
                          {"componentType", component_type},
                          {"count", data.size() / components},
                          {"type", type}};
    if (with_bounds) {
      std::vector<double> lo(components, 1e30), hi(components, -1e30);
      for (std::size_t i = 0; i < data.size(); ++i) {
        lo[i % components] = std::min(lo[i % components], static_cast<double>(data[i]));
        hi[i % components] = std::max(hi[i % components], static_cast<double>(data[i]));
      }
      acc["min"] = lo;
      acc["max"] = hi;
    }
    json["accessors"].push_back(acc);
    return static_cast<int>(json["accessors"].size() - 1);
  }

  std::vector<std::uint8_t> glb() const {
    std::string text = json.dump();
    while (text.size() % 4 != 0)
      text.push_back(' ');
    std::vector<std::uint8_t> padded = bin;
    while (padded.size() % 4 != 0)
      padded.push_back(0);
    std::vector<std::uint8_t> out;
    auto u32 = [&out](std::uint32_t v) {
      for (int i = 0; i < 4; ++i)
        out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
    };
    u32(0x46546C67);  // "glTF"
    u32(2);
    u32(static_cast<std::uint32_t>(12 + 8 + text.size() + 8 + padded.size()));
    u32(static_cast<std::uint32_t>(text.size()));
    u32(0x4E4F534A);  // "JSON"
    out.insert(out.end(), text.begin(), text.end());
    u32(static_cast<std::uint32_t>(padded.size()));
    u32(0x004E4942);  // "BIN\0"
    out.insert(out.end(), padded.begin(), padded.end());
    return out;
  }
};

constexpr int kFloat = 5126, kUShort = 5123;

// Nodes 0..kBoneCount-1 are the bones, then the mesh node; one scene holding both roots.
void add_nodes(nlohmann::json& j, const std::vector<Bone>& bones) {
  for (int b = 0; b < kBoneCount; ++b) {
    const V3 local =
        bones[b].parent < 0 ? bones[b].joint : bones[b].joint - bones[bones[b].parent].joint;
    nlohmann::json node = {{"name", bones[b].name}, {"translation", {local.x, local.y, local.z}}};
    std::vector<int> children;
    for (int c = 0; c < kBoneCount; ++c)
      if (bones[c].parent == b) children.push_back(c);
    if (!children.empty()) node["children"] = children;
    j["nodes"].push_back(node);
  }
  j["nodes"].push_back({{"name", "body"}, {"mesh", 0}, {"skin", 0}});
  j["scenes"] = {{{"name", "pdm_walker"}, {"nodes", {kHips, kBoneCount}}}};
  j["scene"] = 0;
}

void add_materials(nlohmann::json& j) {
  const struct {
    const char* name;
    std::array<double, 4> colour;
  } materials[] = {{"shirt", {0.25, 0.45, 0.75, 1}},
                   {"trousers", {0.18, 0.2, 0.26, 1}},
                   {"skin", {0.80, 0.62, 0.50, 1}},
                   {"shoes", {0.12, 0.10, 0.09, 1}}};
  for (const auto& m : materials)
    j["materials"].push_back(
        {{"name", m.name},
         {"pbrMetallicRoughness",
          {{"baseColorFactor", m.colour}, {"metallicFactor", 0.0}, {"roughnessFactor", 0.8}}}});
}

// One primitive per body part, its material the part's index.
void add_mesh(GltfBuilder& g) {
  nlohmann::json primitives = nlohmann::json::array();
  int material = 0;
  for (const Part& p : make_parts()) {
    primitives.push_back({{"attributes",
                           {{"POSITION", g.accessor(p.positions, kFloat, "VEC3", 3, true, 34962)},
                            {"NORMAL", g.accessor(p.normals, kFloat, "VEC3", 3, false, 34962)},
                            {"JOINTS_0", g.accessor(p.joints, kUShort, "VEC4", 4, false, 34962)},
                            {"WEIGHTS_0", g.accessor(p.weights, kFloat, "VEC4", 4, false, 34962)}}},
                          {"indices", g.accessor(p.indices, kUShort, "SCALAR", 1, false, 34963)},
                          {"material", material++}});
  }
  g.json["meshes"] = {{{"name", "pdm_walker"}, {"primitives", primitives}}};
}

// The skin: every bone a joint, its inverse bind matrix a translation by -joint.
void add_skin(GltfBuilder& g, const std::vector<Bone>& bones) {
  std::vector<float> inverse_bind;
  for (const Bone& b : bones) {
    const float m[16] = {1,
                         0,
                         0,
                         0,
                         0,
                         1,
                         0,
                         0,
                         0,
                         0,
                         1,
                         0,
                         static_cast<float>(-b.joint.x),
                         static_cast<float>(-b.joint.y),
                         static_cast<float>(-b.joint.z),
                         1};
    inverse_bind.insert(inverse_bind.end(), m, m + 16);
  }
  std::vector<int> joints;
  for (int b = 0; b < kBoneCount; ++b)
    joints.push_back(b);
  g.json["skins"] = {
      {{"name", "skeleton"},
       {"joints", joints},
       {"skeleton", kHips},
       {"inverseBindMatrices", g.accessor(inverse_bind, kFloat, "MAT4", 16, false)}}};
}

// The walk and idle clips, linear samplers over one shared time accessor per clip.
void add_animations(GltfBuilder& g, const std::vector<Bone>& bones) {
  for (const Clip& clip : {make_walk(bones), make_idle(bones)}) {
    const int input = g.accessor(clip.times, kFloat, "SCALAR", 1, true);
    nlohmann::json anim = {{"name", clip.name}};
    for (const Track& t : clip.tracks) {
      const int output = g.accessor(t.values, kFloat, t.translation ? "VEC3" : "VEC4",
                                    t.translation ? 3 : 4, false);
      anim["samplers"].push_back(
          {{"input", input}, {"output", output}, {"interpolation", "LINEAR"}});
      anim["channels"].push_back(
          {{"sampler", anim["samplers"].size() - 1},
           {"target", {{"node", t.bone}, {"path", t.translation ? "translation" : "rotation"}}}});
    }
    g.json["animations"].push_back(anim);
  }
}

// The accessors go into the binary chunk in call order: mesh, skin, animations.
std::vector<std::uint8_t> build_glb() {
  const auto bones = make_bones();
  GltfBuilder g;
  add_nodes(g.json, bones);
  add_materials(g.json);
  add_mesh(g);
  add_skin(g, bones);
  add_animations(g, bones);
  g.json["buffers"] = {{{"byteLength", (g.bin.size() + 3) / 4 * 4}}};
  return g.glb();
}

}  // namespace

static int write_character(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_character OUT.glb\n");
    return 2;
  }
  const auto glb = build_glb();
  const std::string tmp = std::string(argv[1]) + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out.write(reinterpret_cast<const char*>(glb.data()), static_cast<std::streamsize>(glb.size()));
    if (!out) {
      std::fprintf(stderr, "make_character: cannot write %s\n", tmp.c_str());
      return 1;
    }
  }
  if (std::rename(tmp.c_str(), argv[1]) != 0) {
    std::fprintf(stderr, "make_character: cannot rename to %s\n", argv[1]);
    return 1;
  }
  return 0;
}

int main(int argc, char** argv) {
  try {
    return write_character(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "make_character: %s\n", e.what());
    return 1;
  }
}
