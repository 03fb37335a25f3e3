#pragma once
// An animated character loaded through assimp (glTF 2.0, FBX, and whatever else assimp reads):
// node hierarchy, skinned meshes and rigid meshes parented to animated nodes, a walk clip and an
// idle clip, normalised to a fixed height, feet on the ground, facing +Z (renderer model space:
// Y up). CPU-skinned per agent by the renderer.
#include <array>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace pdm::renderer {

/// Where one agent is in its animation.
struct PoseState {
  double walk_phase = 0.0;   ///< walk cycle phase in cycles (fraction part is used)
  double walk_weight = 0.0;  ///< 0 = idle pose, 1 = walk pose
  double idle_time_s = 0.0;  ///< time into the idle clip, seconds (wraps)
};

/// Colour region of a vertex; the renderer colours regions per agent.
enum class Region : unsigned char { material = 0, shirt = 1, trousers = 2, skin = 3 };

/// The character's vertices as drawn: positions and normals in model space (metres, Y up,
/// facing +Z, feet at y = 0), one entry per vertex.
struct SkinnedVertices {
  std::vector<std::array<float, 3>> positions_m;
  std::vector<std::array<float, 3>> normals;
};

class Character {
 public:
  /// Loads a model. Throws InputError naming the file when it is missing, unreadable, or has no
  /// triangle mesh.
  static Character load(const std::filesystem::path& path);
  /// The project's own character (generated at build time; see docs/renderer.md).
  static Character load_default();
  /// Path of the generated default character in the build tree.
  static std::filesystem::path default_path();

  Character(Character&&) noexcept;
  Character& operator=(Character&&) noexcept;
  ~Character();

  const std::filesystem::path& path() const;
  /// Names of all clips in the file, in file order.
  std::vector<std::string> clip_names() const;
  /// The clips chosen as walk and idle ("" when the model has none: bind pose is used).
  const std::string& walk_clip() const;
  const std::string& idle_clip() const;
  double walk_cycle_s() const;  ///< duration of the walk clip, seconds
  /// Distance covered per walk cycle at the drawn size, metres: feet sweep / 0.6 stance share.
  double stride_m() const;
  double height_m() const;  ///< drawn height (fixed, 1.75 m)
  std::size_t vertex_count() const;
  std::size_t triangle_count() const;
  /// Triangle list (indices into the vertex arrays), counter-clockwise from outside.
  const std::vector<unsigned>& indices() const;
  /// Per-vertex base colour (linear 0..1 RGB, from the material) and colour region.
  const std::vector<std::array<float, 3>>& base_colours() const;
  const std::vector<Region>& regions() const;

  /// Skins the character into `out` for the given animation state.
  void skin(const PoseState& state, SkinnedVertices& out) const;

 private:
  struct Impl;
  explicit Character(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace pdm::renderer
