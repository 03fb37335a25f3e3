// Character loading through assimp and CPU skinning. Every mesh is reduced to one form: a vertex
// is Σ wᵢ · N · Global(nodeᵢ) · Offsetᵢ · v with at most 4 renormalised weights. Skinned meshes
// use their bones (Offset = inverse bind matrix); rigid meshes hang off their own node with
// weight 1 and Offset = identity, which is what makes RobotExpressive's parts move.
#include "pdm/renderer/character.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <assimp/Importer.hpp>
#include <cmath>
#include <fstream>
#include <map>

#include "pdm/common/error.h"

#ifndef PDM_DEFAULT_CHARACTER
#define PDM_DEFAULT_CHARACTER "pdm_walker.glb"
#endif

namespace pdm::renderer {
namespace {

constexpr double kDrawnHeightM = 1.75;
constexpr double kStanceShare = 0.6;  // share of a walk cycle a foot is on the ground
constexpr int kMaxWeights = 4;

using Mat4 = Eigen::Matrix4f;
using Affine = Eigen::Affine3f;

struct Trs {
  Eigen::Vector3f t = Eigen::Vector3f::Zero();
  Eigen::Quaternionf r = Eigen::Quaternionf::Identity();
  Eigen::Vector3f s = Eigen::Vector3f::Ones();
  Affine matrix() const {
    Affine m = Affine::Identity();
    m.translate(t);
    m.rotate(r);
    m.scale(s);
    return m;
  }
};

template <class V>
struct Key {
  float time_s;
  V value;
};

struct Channel {
  int node = -1;
  std::vector<Key<Eigen::Vector3f>> positions, scales;
  std::vector<Key<Eigen::Quaternionf>> rotations;
};

struct Clip {
  std::string name;
  float duration_s = 0;
  std::vector<Channel> channels;
};

struct Node {
  std::string name;
  int parent = -1;
  Trs bind;
};

struct Influence {
  std::array<int, kMaxWeights> slot{};
  std::array<float, kMaxWeights> weight{};
};

struct JointSlot {
  int node;
  Mat4 offset;
};

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string one_line(std::string s) {
  std::replace(s.begin(), s.end(), '\n', ' ');
  while (!s.empty() && (s.back() == ' ' || s.back() == '\r'))
    s.pop_back();
  return s;
}

Mat4 to_eigen(const aiMatrix4x4& m) {
  Mat4 out;
  out << m.a1, m.a2, m.a3, m.a4, m.b1, m.b2, m.b3, m.b4, m.c1, m.c2, m.c3, m.c4, m.d1, m.d2, m.d3,
      m.d4;
  return out;
}

Trs decompose(const aiMatrix4x4& m) {
  aiVector3D s, t;
  aiQuaternion r;
  m.Decompose(s, r, t);
  Trs out;
  out.t = {t.x, t.y, t.z};
  out.r = Eigen::Quaternionf(r.w, r.x, r.y, r.z).normalized();
  out.s = {s.x, s.y, s.z};
  return out;
}

template <class V, class Lerp>
V sample(const std::vector<Key<V>>& keys, float t, Lerp lerp) {
  if (keys.size() == 1 || t <= keys.front().time_s) return keys.front().value;
  if (t >= keys.back().time_s) return keys.back().value;
  const auto hi = std::upper_bound(keys.begin(), keys.end(), t,
                                   [](float x, const Key<V>& k) { return x < k.time_s; });
  const auto lo = hi - 1;
  const float span = hi->time_s - lo->time_s;
  const float u = span > 0 ? (t - lo->time_s) / span : 0.0F;
  return lerp(lo->value, hi->value, u);
}

Eigen::Vector3f lerp3(const Eigen::Vector3f& a, const Eigen::Vector3f& b, float u) {
  return a + (b - a) * u;
}
Eigen::Quaternionf slerp(const Eigen::Quaternionf& a, const Eigen::Quaternionf& b, float u) {
  return a.slerp(u, b).normalized();
}

// Score for choosing a clip by name: higher is better, 0 = not this kind of clip.
int clip_score(const std::string& raw, const std::vector<std::string>& exact,
               const std::string& contains, const std::vector<std::string>& reject) {
  std::string name = lower(raw);
  if (const auto bar = name.rfind('|'); bar != std::string::npos) name = name.substr(bar + 1);
  for (const auto& e : exact)
    if (name == e) return 3;
  if (name.find(contains) == std::string::npos) return 0;
  for (const auto& r : reject)
    if (name.find(r) != std::string::npos) return 0;
  return 2;
}

Region region_from_material(const std::string& raw) {
  const std::string name = lower(raw);
  for (const char* key : {"shirt", "torso", "top", "jacket"})
    if (name.find(key) != std::string::npos) return Region::shirt;
  for (const char* key : {"trouser", "pant", "jeans"})
    if (name.find(key) != std::string::npos) return Region::trousers;
  if (name.find("skin") != std::string::npos) return Region::skin;
  return Region::material;
}

}  // namespace

struct Character::Impl {
  std::filesystem::path path;
  std::vector<Node> nodes;  // parents before children
  std::vector<JointSlot> slots;
  std::vector<Clip> clips;
  int walk = -1, idle = -1;
  std::string walk_name, idle_name;
  double stride_m = 1.4;
  Mat4 normalise = Mat4::Identity();  // model file space -> drawn model space

  std::vector<Eigen::Vector3f> positions, normals;
  std::vector<Influence> influences;
  std::vector<unsigned> indices;
  std::vector<std::array<float, 3>> colours;
  std::vector<Region> regions;

  std::map<const aiNode*, int> node_index;

  void add_nodes(const aiNode* node, int parent) {
    nodes.push_back({node->mName.C_Str(), parent, decompose(node->mTransformation)});
    const int self = static_cast<int>(nodes.size()) - 1;
    node_index[node] = self;
    for (unsigned i = 0; i < node->mNumChildren; ++i)
      add_nodes(node->mChildren[i], self);
  }

  int find_node(const std::string& name) const {
    for (std::size_t i = 0; i < nodes.size(); ++i)
      if (nodes[i].name == name) return static_cast<int>(i);
    return -1;
  }

  // Samples a clip into `pose` (which holds the bind pose for nodes without channels).
  void sample_clip(int clip, float t, std::vector<Trs>& pose) const {
    if (clip < 0) return;
    for (const Channel& ch : clips[clip].channels) {
      Trs& p = pose[ch.node];
      if (!ch.positions.empty()) p.t = sample(ch.positions, t, lerp3);
      if (!ch.rotations.empty()) p.r = sample(ch.rotations, t, slerp);
      if (!ch.scales.empty()) p.s = sample(ch.scales, t, lerp3);
    }
  }

  float clip_time(int clip, double time_s) const {
    if (clip < 0 || clips[clip].duration_s <= 0) return 0;
    const double d = clips[clip].duration_s;
    return static_cast<float>(time_s - std::floor(time_s / d) * d);
  }

  std::vector<Affine> globals(const PoseState& state) const {
    std::vector<Trs> walk_pose(nodes.size()), idle_pose(nodes.size());
    for (std::size_t i = 0; i < nodes.size(); ++i)
      walk_pose[i] = idle_pose[i] = nodes[i].bind;
    const double w = std::clamp(state.walk_weight, 0.0, 1.0);
    if (w > 0 && walk >= 0) {
      const double phase = state.walk_phase - std::floor(state.walk_phase);
      sample_clip(walk, static_cast<float>(phase * clips[walk].duration_s), walk_pose);
    }
    if (w < 1) sample_clip(idle, clip_time(idle, state.idle_time_s), idle_pose);
    std::vector<Affine> g(nodes.size());
    const auto wf = static_cast<float>(w);
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      Trs p = walk_pose[i];
      if (wf < 1) {
        p.t = lerp3(idle_pose[i].t, walk_pose[i].t, wf);
        p.r = slerp(idle_pose[i].r, walk_pose[i].r, wf);
        p.s = lerp3(idle_pose[i].s, walk_pose[i].s, wf);
      }
      g[i] = nodes[i].parent < 0 ? p.matrix() : g[nodes[i].parent] * p.matrix();
    }
    return g;
  }

  void skin(const PoseState& state, const Mat4& extra, SkinnedVertices& out) const {
    const auto g = globals(state);
    std::vector<Mat4> m(slots.size());
    for (std::size_t s = 0; s < slots.size(); ++s)
      m[s] = extra * g[slots[s].node].matrix() * slots[s].offset;
    out.positions_m.resize(positions.size());
    out.normals.resize(positions.size());
    for (std::size_t v = 0; v < positions.size(); ++v) {
      const Influence& inf = influences[v];
      Eigen::Matrix<float, 3, 4> blend = inf.weight[0] * m[inf.slot[0]].topRows<3>();
      for (int k = 1; k < kMaxWeights && inf.weight[k] > 0; ++k)
        blend += inf.weight[k] * m[inf.slot[k]].topRows<3>();
      const Eigen::Vector3f p = blend.leftCols<3>() * positions[v] + blend.col(3);
      Eigen::Vector3f n = blend.leftCols<3>() * normals[v];
      const float len = n.norm();
      if (len > 0) n /= len;
      out.positions_m[v] = {p.x(), p.y(), p.z()};
      out.normals[v] = {n.x(), n.y(), n.z()};
    }
  }

  // Position of `node` in model space over the walk clip at `samples` phases.
  std::vector<Eigen::Vector3f> node_track(int node, int samples, const Mat4& extra) const {
    std::vector<Eigen::Vector3f> out;
    for (int i = 0; i < samples; ++i) {
      const auto g = globals({static_cast<double>(i) / samples, 1.0, 0.0});
      out.push_back((extra * g[node].matrix()).block<3, 1>(0, 3));
    }
    return out;
  }

  // Per vertex of `mesh`: (weight, slot) of every bone that moves it; adds the bones' slots.
  std::vector<std::vector<std::pair<float, int>>> bone_weights(const aiMesh* mesh) {
    std::vector<std::vector<std::pair<float, int>>> weights(mesh->mNumVertices);
    for (unsigned b = 0; b < mesh->mNumBones; ++b) {
      const aiBone* bone = mesh->mBones[b];
      const int bone_node = find_node(bone->mName.C_Str());
      if (bone_node < 0) continue;
      slots.push_back({bone_node, to_eigen(bone->mOffsetMatrix)});
      for (unsigned w = 0; w < bone->mNumWeights; ++w)
        if (bone->mWeights[w].mVertexId < mesh->mNumVertices && bone->mWeights[w].mWeight > 0)
          weights[bone->mWeights[w].mVertexId].emplace_back(bone->mWeights[w].mWeight,
                                                            static_cast<int>(slots.size()) - 1);
    }
    return weights;
  }

  // The 4 largest weights (ties broken by slot for determinism), renormalised; a vertex
  // without weights follows `rigid_slot`.
  static Influence influence_of(std::vector<std::pair<float, int>>& list, int rigid_slot) {
    std::sort(list.begin(), list.end(), [](const auto& a, const auto& b) { return a > b; });
    if (list.size() > kMaxWeights) list.resize(kMaxWeights);
    float sum = 0;
    for (const auto& [w, s] : list)
      sum += w;
    Influence inf;
    if (list.empty() || sum <= 0) {
      inf.slot[0] = rigid_slot;
      inf.weight[0] = 1;
      return inf;
    }
    for (std::size_t i = 0; i < list.size(); ++i) {
      inf.slot[i] = list[i].second;
      inf.weight[i] = list[i].first / sum;
    }
    return inf;
  }

  void load_mesh(const aiScene* scene, const aiMesh* mesh, int self) {
    const auto base = static_cast<unsigned>(positions.size());
    auto weights = bone_weights(mesh);
    // Rigid meshes (and unweighted vertices) follow their own node.
    slots.push_back({self, Mat4::Identity()});
    const int rigid_slot = static_cast<int>(slots.size()) - 1;

    aiColor4D colour(0.7F, 0.7F, 0.7F, 1.0F);
    const aiMaterial* material = scene->mMaterials[mesh->mMaterialIndex];
    if (material->Get(AI_MATKEY_BASE_COLOR, colour) != AI_SUCCESS)
      material->Get(AI_MATKEY_COLOR_DIFFUSE, colour);
    aiString material_name;
    material->Get(AI_MATKEY_NAME, material_name);
    const Region region = region_from_material(material_name.C_Str());

    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      positions.emplace_back(mesh->mVertices[v].x, mesh->mVertices[v].y, mesh->mVertices[v].z);
      normals.emplace_back(mesh->mNormals[v].x, mesh->mNormals[v].y, mesh->mNormals[v].z);
      influences.push_back(influence_of(weights[v], rigid_slot));
      colours.push_back({colour.r, colour.g, colour.b});
      regions.push_back(region);
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;
      for (unsigned i = 0; i < 3; ++i)
        indices.push_back(base + face.mIndices[i]);
    }
  }

  void load_meshes(const aiScene* scene, const aiNode* node) {
    const int self = node_index.at(node);
    for (unsigned k = 0; k < node->mNumMeshes; ++k) {
      const aiMesh* mesh = scene->mMeshes[node->mMeshes[k]];
      if ((mesh->mPrimitiveTypes & aiPrimitiveType_TRIANGLE) == 0 || !mesh->HasNormals()) continue;
      load_mesh(scene, mesh, self);
    }
    for (unsigned i = 0; i < node->mNumChildren; ++i)
      load_meshes(scene, node->mChildren[i]);
  }

  void load_clips(const aiScene* scene) {
    for (unsigned a = 0; a < scene->mNumAnimations; ++a) {
      const aiAnimation* anim = scene->mAnimations[a];
      // assimp stores times in ticks; glTF2 uses 1000 ticks per second (milliseconds)
      const double tps = anim->mTicksPerSecond > 0 ? anim->mTicksPerSecond : 25.0;
      Clip clip;
      clip.name = anim->mName.C_Str();
      clip.duration_s = static_cast<float>(anim->mDuration / tps);
      for (unsigned c = 0; c < anim->mNumChannels; ++c) {
        const aiNodeAnim* ch = anim->mChannels[c];
        Channel out;
        out.node = find_node(ch->mNodeName.C_Str());
        if (out.node < 0) continue;
        for (unsigned k = 0; k < ch->mNumPositionKeys; ++k) {
          const auto& key = ch->mPositionKeys[k];
          out.positions.push_back(
              {static_cast<float>(key.mTime / tps), {key.mValue.x, key.mValue.y, key.mValue.z}});
        }
        for (unsigned k = 0; k < ch->mNumRotationKeys; ++k) {
          const auto& key = ch->mRotationKeys[k];
          out.rotations.push_back(
              {static_cast<float>(key.mTime / tps),
               Eigen::Quaternionf(key.mValue.w, key.mValue.x, key.mValue.y, key.mValue.z)
                   .normalized()});
        }
        for (unsigned k = 0; k < ch->mNumScalingKeys; ++k) {
          const auto& key = ch->mScalingKeys[k];
          out.scales.push_back(
              {static_cast<float>(key.mTime / tps), {key.mValue.x, key.mValue.y, key.mValue.z}});
        }
        clip.channels.push_back(std::move(out));
      }
      clips.push_back(std::move(clip));
    }
    int best_walk = 0, best_idle = 0;
    for (std::size_t i = 0; i < clips.size(); ++i) {
      const int ws = clip_score(clips[i].name, {"walk", "walking", "walk_cycle", "walkcycle"},
                                "walk", {"jump", "run", "back"});
      const int is = std::max(clip_score(clips[i].name, {"idle"}, "idle", {}),
                              clip_score(clips[i].name, {"stand"}, "breath", {}));
      if (ws > best_walk) best_walk = ws, walk = static_cast<int>(i);
      if (is > best_idle) best_idle = is, idle = static_cast<int>(i);
    }
    // A model with one unnamed/other clip (Cesium Man): that clip is its walk.
    if (walk < 0 && clips.size() == 1 && idle != 0) walk = 0;
    if (walk >= 0) walk_name = clips[walk].name.empty() ? "(unnamed)" : clips[walk].name;
    if (idle >= 0) idle_name = clips[idle].name.empty() ? "(unnamed)" : clips[idle].name;
  }

  // Bounding box of the skinned vertices in the rest state under `extra`.
  Eigen::AlignedBox3f bounds(const Mat4& extra, const PoseState& state) const {
    SkinnedVertices v;
    skin(state, extra, v);
    Eigen::AlignedBox3f box;
    for (const auto& p : v.positions_m)
      box.extend(Eigen::Vector3f(p[0], p[1], p[2]));
    return box;
  }

  // Up axis, scale to the drawn height, feet on the ground, face +Z, then the stride.
  void normalise_model(const aiScene* scene) {
    const PoseState rest{0.0, 0.0, 0.0};  // idle clip at t = 0, or the bind pose
    Mat4 up = Mat4::Identity();
    int up_axis = 1;
    if (scene->mMetaData != nullptr) scene->mMetaData->Get("UpAxis", up_axis);
    Eigen::Vector3f ext = bounds(up, rest).sizes();
    if (up_axis == 2 || (ext.z() > 1.3F * ext.y() && ext.z() >= 0.8F * ext.x())) {
      up.topLeftCorner<3, 3>() =
          Eigen::AngleAxisf(-static_cast<float>(M_PI) / 2, Eigen::Vector3f::UnitX()).matrix();
      ext = bounds(up, rest).sizes();
    }
    if (!(ext.y() > 0)) throw InputError(path.string(), 0, "", "model has zero height");
    const float scale = static_cast<float>(kDrawnHeightM) / ext.y();
    Mat4 scaled = Mat4::Identity();
    scaled.topLeftCorner<3, 3>() *= scale;
    scaled = scaled * up;

    // Forward: while a foot is low (on the ground) it moves backwards relative to the body.
    Eigen::Vector3f forward(0, 0, 1);
    int foot = -1;
    if (walk >= 0) foot = pick_foot(scaled);
    if (foot >= 0) {
      const auto track = node_track(foot, 64, scaled);
      float lo = 1e30F, hi = -1e30F;
      for (const auto& p : track)
        lo = std::min(lo, p.y()), hi = std::max(hi, p.y());
      Eigen::Vector3f back = Eigen::Vector3f::Zero();
      for (std::size_t i = 0; i < track.size(); ++i) {
        const auto& p = track[i];
        const auto& q = track[(i + 1) % track.size()];
        if (p.y() <= lo + 0.3F * (hi - lo)) back += q - p;
      }
      back.y() = 0;
      if (back.norm() > 0.01F) forward = -back.normalized();
    }
    Mat4 face = Mat4::Identity();
    face.topLeftCorner<3, 3>() =
        Eigen::AngleAxisf(-std::atan2(forward.x(), forward.z()), Eigen::Vector3f::UnitY()).matrix();
    Mat4 oriented = face * scaled;
    const Eigen::AlignedBox3f box = bounds(oriented, rest);
    Mat4 shift = Mat4::Identity();
    shift.block<3, 1>(0, 3) = Eigen::Vector3f(-box.center().x(), -box.min().y(), -box.center().z());
    normalise = shift * oriented;

    stride_m = 0.8 * kDrawnHeightM;
    if (foot >= 0) {
      const auto track = node_track(foot, 64, normalise);
      float lo = 1e30F, hi = -1e30F;
      for (const auto& p : track)
        lo = std::min(lo, p.z()), hi = std::max(hi, p.z());
      const double stride = (hi - lo) / kStanceShare;
      if (stride > 0.3 && stride < 3.0) stride_m = stride;
    }
  }

  // The lowest (in the rest pose) node that drives vertices and moves during the walk clip.
  int pick_foot(const Mat4& extra) const {
    const auto rest = globals({0.0, 0.0, 0.0});
    int best = -1;
    float best_y = 1e30F;
    std::vector<bool> used(nodes.size(), false);
    for (const auto& s : slots)
      used[s.node] = true;
    for (std::size_t n = 0; n < nodes.size(); ++n) {
      if (!used[n]) continue;
      const auto track = node_track(static_cast<int>(n), 16, extra);
      float travel = 0;
      for (const auto& p : track)
        travel = std::max(travel, (p - track[0]).norm());
      if (travel < 0.1F) continue;  // metres at the drawn size
      const float y = (extra * rest[n].matrix())(1, 3);
      if (y < best_y) best_y = y, best = static_cast<int>(n);
    }
    return best;
  }
};

Character::Character(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Character::Character(Character&&) noexcept = default;
Character& Character::operator=(Character&&) noexcept = default;
Character::~Character() = default;

std::filesystem::path Character::default_path() {
  return PDM_DEFAULT_CHARACTER;
}

Character Character::load_default() {
  return load(default_path());
}

Character Character::load(const std::filesystem::path& path) {
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) throw InputError(path.string(), 0, "", "cannot open character model file");
  }
  Assimp::Importer importer;
  const aiScene* scene =
      importer.ReadFile(path.string(), aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                                           aiProcess_LimitBoneWeights | aiProcess_GenSmoothNormals |
                                           aiProcess_SortByPType);
  if (scene == nullptr || scene->mRootNode == nullptr ||
      (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) != 0)
    throw InputError(path.string(), 0, "",
                     "not a readable 3-D model: " + one_line(importer.GetErrorString()));
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  impl->add_nodes(scene->mRootNode, -1);
  impl->load_meshes(scene, scene->mRootNode);
  if (impl->indices.empty())
    throw InputError(path.string(), 0, "", "model has no triangle mesh with normals");
  impl->load_clips(scene);
  impl->normalise_model(scene);

  // Shirt rule when no material is named like a shirt: upper-body band of the rest pose.
  if (std::none_of(impl->regions.begin(), impl->regions.end(),
                   [](Region r) { return r == Region::shirt; })) {
    SkinnedVertices rest;
    impl->skin({0.0, 0.0, 0.0}, impl->normalise, rest);
    for (std::size_t v = 0; v < rest.positions_m.size(); ++v) {
      const double h = rest.positions_m[v][1] / kDrawnHeightM;
      if (h >= 0.50 && h <= 0.80) impl->regions[v] = Region::shirt;
    }
  }
  return Character(std::move(impl));
}

const std::filesystem::path& Character::path() const {
  return impl_->path;
}
std::vector<std::string> Character::clip_names() const {
  std::vector<std::string> out;
  for (const auto& c : impl_->clips)
    out.push_back(c.name);
  return out;
}
const std::string& Character::walk_clip() const {
  return impl_->walk_name;
}
const std::string& Character::idle_clip() const {
  return impl_->idle_name;
}
double Character::walk_cycle_s() const {
  return impl_->walk >= 0 ? impl_->clips[impl_->walk].duration_s : 1.0;
}
double Character::stride_m() const {
  return impl_->stride_m;
}
double Character::height_m() const {
  return kDrawnHeightM;
}
std::size_t Character::vertex_count() const {
  return impl_->positions.size();
}
std::size_t Character::triangle_count() const {
  return impl_->indices.size() / 3;
}
const std::vector<unsigned>& Character::indices() const {
  return impl_->indices;
}
const std::vector<std::array<float, 3>>& Character::base_colours() const {
  return impl_->colours;
}
const std::vector<Region>& Character::regions() const {
  return impl_->regions;
}

void Character::skin(const PoseState& state, SkinnedVertices& out) const {
  impl_->skin(state, impl_->normalise, out);
}

}  // namespace pdm::renderer
