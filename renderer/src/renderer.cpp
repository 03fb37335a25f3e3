// The OSMesa renderer. Facts in docs/renderer.md ("Drawing") drive the design: llvmpipe's geometry
// stage runs on the calling thread, so characters are skinned on the CPU into one dynamic vertex
// buffer and drawn with back-face culling in a single call; MSAA uses multisample
// renderbuffers resolved by a blit.
#define GL_GLEXT_PROTOTYPES 1
#include "pdm/renderer/renderer.h"

#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/osmesa.h>
#include <malloc.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <mutex>
#include <set>
#include <string>

#include "palette.h"
#include "pdm/common/error.h"

namespace pdm::renderer {
namespace {

constexpr int kFloatsPerVertex = 9;  // position, normal, colour

// llvmpipe allocates and frees large vertex buffers on every draw. With glibc's default
// settings the heap top is returned to the kernel after each frame and faulted back in on the
// next, which made some crowd sizes 6-12x slower (docs/renderer.md, "Drawing"). Keep the heap.
void keep_heap_for_llvmpipe() {
  static std::once_flag once;
  std::call_once(once, [] {
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, 512 << 20);
    mallopt(M_TOP_PAD, 64 << 20);
  });
}

// Gallium OSMesa shares one framebuffer object (colour and depth textures and the pointer to the
// user buffer it copies into) between every context whose default framebuffer has the same
// format and size (osmesa_find_buffer). Two renderers of the same size on two threads then drew
// into the same textures, and a flush could write into the buffer of a renderer that had just
// been destroyed, i.e. freed memory reused by the other thread's encoder: the non-reproducible
// MP4s of issue #3. So each live renderer binds a default framebuffer of its own, 1 x slot
// pixels with a slot no other live renderer has, and draws only into its own FBOs.
class FramebufferSlots {
 public:
  static int acquire() {
    std::lock_guard lock(mutex());
    auto& used = slots();
    int slot = 1;
    while (used.count(slot) != 0)
      ++slot;
    used.insert(slot);
    return slot;
  }
  static void release(int slot) {
    std::lock_guard lock(mutex());
    slots().erase(slot);
  }

 private:
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  static std::set<int>& slots() {
    static std::set<int> s;
    return s;
  }
};

const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec3 a_colour;
uniform mat4 u_view_proj;
out vec3 v_pos;
out vec3 v_normal;
out vec3 v_colour;
void main() {
  v_pos = a_pos;
  v_normal = a_normal;
  v_colour = a_colour;
  gl_Position = u_view_proj * vec4(a_pos, 1.0);
}
)";

// Lambert + hemisphere ambient + a little specular. The ground gets a box-filtered 1 m checker
// (filtered so it does not shimmer in the distance; MSAA only smooths edges).
const char* kFragmentShader = R"(#version 330 core
in vec3 v_pos;
in vec3 v_normal;
in vec3 v_colour;
uniform vec3 u_light_dir;
uniform vec3 u_eye;
uniform int u_ground;
out vec4 o_colour;
float checker(vec2 p) {
  vec2 w = fwidth(p) + 1e-4;
  vec2 i = 2.0 * (abs(fract((p - 0.5 * w) * 0.5) - 0.5) - abs(fract((p + 0.5 * w) * 0.5) - 0.5)) / w;
  return 0.5 - 0.5 * i.x * i.y;
}
void main() {
  vec3 n = normalize(v_normal);
  vec3 c = v_colour;
  float spec_strength = 0.12;
  if (u_ground == 1) {
    c *= mix(0.94, 1.04, checker(v_pos.xz));
    spec_strength = 0.0;
  }
  float diffuse = max(dot(n, u_light_dir), 0.0);
  vec3 h = normalize(u_light_dir + normalize(u_eye - v_pos));
  float spec = spec_strength * pow(max(dot(n, h), 0.0), 24.0);
  vec3 ambient = mix(vec3(0.30, 0.29, 0.27), vec3(0.45, 0.47, 0.52), 0.5 + 0.5 * n.y);
  o_colour = vec4(c * (ambient + 0.72 * diffuse) + vec3(spec), 1.0);
}
)";

using Vec3f = Eigen::Vector3f;

// Simulation frame (x, y ground, z up) to GL frame (Y up): a proper rotation.
Vec3f to_gl(float x, float y, float z) {
  return {x, z, -y};
}

struct Mesh {
  std::vector<float> vertices;
  void add(const Vec3f& p, const Vec3f& n, const std::array<float, 3>& c) {
    vertices.insert(vertices.end(), {p.x(), p.y(), p.z(), n.x(), n.y(), n.z(), c[0], c[1], c[2]});
  }
  void triangle(const Vec3f& a, const Vec3f& b, const Vec3f& c, const Vec3f& n,
                const std::array<float, 3>& col) {
    add(a, n, col);
    add(b, n, col);
    add(c, n, col);
  }
  std::size_t vertex_count() const { return vertices.size() / kFloatsPerVertex; }
};

double signed_area(const std::vector<sim::Vec2>& p) {
  double a = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto& u = p[i];
    const auto& v = p[(i + 1) % p.size()];
    a += static_cast<double>(u.x) * v.y - static_cast<double>(v.x) * u.y;
  }
  return a / 2;
}

bool inside_triangle(sim::Vec2 p, sim::Vec2 a, sim::Vec2 b, sim::Vec2 c) {
  return sim::det(b - a, p - a) >= 0 && sim::det(c - b, p - b) >= 0 && sim::det(a - c, p - c) >= 0;
}

// Ear clipping of a simple polygon (counter-clockwise); returns index triples.
std::vector<std::array<std::size_t, 3>> triangulate(const std::vector<sim::Vec2>& poly) {
  std::vector<std::size_t> idx(poly.size());
  for (std::size_t i = 0; i < idx.size(); ++i)
    idx[i] = i;
  std::vector<std::array<std::size_t, 3>> out;
  while (idx.size() > 3) {
    bool clipped = false;
    for (std::size_t k = 0; k < idx.size() && !clipped; ++k) {
      const std::size_t a = idx[(k + idx.size() - 1) % idx.size()], b = idx[k],
                        c = idx[(k + 1) % idx.size()];
      if (sim::det(poly[b] - poly[a], poly[c] - poly[b]) <= 0) continue;
      bool empty = true;
      for (std::size_t j : idx)
        if (j != a && j != b && j != c && inside_triangle(poly[j], poly[a], poly[b], poly[c]))
          empty = false;
      if (!empty) continue;
      out.push_back({a, b, c});
      idx.erase(idx.begin() + static_cast<std::ptrdiff_t>(k));
      clipped = true;
    }
    if (!clipped) break;  // degenerate polygon: fan the rest
  }
  for (std::size_t k = 1; k + 1 < idx.size(); ++k)
    out.push_back({idx[0], idx[k], idx[k + 1]});
  return out;
}

// A wall polygon as a closed prism; sides are double-sided so polygon orientation (obstacle or
// enclosing boundary) does not matter.
void add_wall(Mesh& mesh, std::vector<sim::Vec2> poly, float height_m) {
  constexpr std::array<float, 3> kWall{0.66F, 0.64F, 0.61F};
  constexpr std::array<float, 3> kTop{0.55F, 0.53F, 0.50F};
  if (poly.size() == 2) {  // a segment: give it 0.15 m thickness
    const sim::Vec2 d = poly[1] - poly[0];
    const float len = sim::abs(d);
    if (len <= 0) return;
    const sim::Vec2 n = sim::Vec2{-d.y, d.x} * (0.075F / len);
    poly = {poly[0] - n, poly[1] - n, poly[1] + n, poly[0] + n};
  }
  if (poly.size() < 3) return;
  if (signed_area(poly) < 0) std::reverse(poly.begin(), poly.end());
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const sim::Vec2 a = poly[i], b = poly[(i + 1) % poly.size()];
    const Vec3f a0 = to_gl(a.x, a.y, 0), b0 = to_gl(b.x, b.y, 0);
    const Vec3f a1 = to_gl(a.x, a.y, height_m), b1 = to_gl(b.x, b.y, height_m);
    const sim::Vec2 e = b - a;
    const float len = sim::abs(e);
    if (len <= 0) continue;
    const Vec3f out = to_gl(e.y / len, -e.x / len, 0);  // outward for a CCW polygon
    mesh.triangle(a0, b0, b1, out, kWall);
    mesh.triangle(a0, b1, a1, out, kWall);
    mesh.triangle(a0, b1, b0, -out, kWall);
    mesh.triangle(a0, a1, b1, -out, kWall);
  }
  for (const auto& t : triangulate(poly)) {
    const auto p = [&](std::size_t i) { return to_gl(poly[i].x, poly[i].y, height_m); };
    mesh.triangle(p(t[0]), p(t[1]), p(t[2]), Vec3f(0, 1, 0), kTop);
  }
}

void add_disk(Mesh& mesh, sim::Vec2 centre, float radius_m, float z_m,
              const std::array<float, 3>& colour) {
  constexpr int kSegments = 40;
  const Vec3f c = to_gl(centre.x, centre.y, z_m);
  for (int s = 0; s < kSegments; ++s) {
    const double a0 = 2 * M_PI * s / kSegments, a1 = 2 * M_PI * (s + 1) / kSegments;
    const Vec3f p0 = to_gl(centre.x + radius_m * static_cast<float>(std::cos(a0)),
                           centre.y + radius_m * static_cast<float>(std::sin(a0)), z_m);
    const Vec3f p1 = to_gl(centre.x + radius_m * static_cast<float>(std::cos(a1)),
                           centre.y + radius_m * static_cast<float>(std::sin(a1)), z_m);
    mesh.triangle(c, p0, p1, Vec3f(0, 1, 0), colour);
  }
}

Eigen::Matrix4f look_at(const Vec3f& eye, const Vec3f& target, const Vec3f& up) {
  const Vec3f f = (target - eye).normalized();
  const Vec3f s = f.cross(up).normalized();
  const Vec3f u = s.cross(f);
  Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
  m.row(0) << s.x(), s.y(), s.z(), -s.dot(eye);
  m.row(1) << u.x(), u.y(), u.z(), -u.dot(eye);
  m.row(2) << -f.x(), -f.y(), -f.z(), f.dot(eye);
  return m;
}

Eigen::Matrix4f perspective(float fov_y_rad, float aspect, float near_m, float far_m) {
  const float t = 1.0F / std::tan(fov_y_rad / 2);
  Eigen::Matrix4f m = Eigen::Matrix4f::Zero();
  m(0, 0) = t / aspect;
  m(1, 1) = t;
  m(2, 2) = (far_m + near_m) / (near_m - far_m);
  m(2, 3) = 2 * far_m * near_m / (near_m - far_m);
  m(3, 2) = -1;
  return m;
}

GLuint compile(GLenum type, const char* source) {
  const GLuint shader = glCreateShader(type);
  glShaderSource(shader, 1, &source, nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[1024] = {};
    glGetShaderInfoLog(shader, sizeof log, nullptr, log);
    throw RuntimeError(std::string("renderer: shader compile failed: ") + log);
  }
  return shader;
}

}  // namespace

#if defined(__SANITIZE_ADDRESS__)
// Mesa 22.3's OSMesa keeps the framebuffers made by OSMesaMakeCurrent (and a few screen objects)
// until process exit, after OSMesaDestroyContext: LeakSanitizer would fail every renderer
// process in the sanitizer build. Only leaks whose stack passes through libOSMesa are ignored.
extern "C" const char* __lsan_default_suppressions() {
  return "leak:libOSMesa.so\n";
}
#endif

std::array<std::uint8_t, 4> Image::pixel(int x, int y_from_top) const {
  const std::size_t row = static_cast<std::size_t>(height - 1 - y_from_top);
  const std::size_t i = (row * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)) * 4;
  return {rgba[i], rgba[i + 1], rgba[i + 2], rgba[i + 3]};
}

struct Renderer::Impl {
  RenderSettings settings;
  const Character* character;
  OSMesaContext context = nullptr;
  int slot = 0;                         // FramebufferSlots: this context's default framebuffer
  std::vector<std::uint8_t> os_buffer;  // OSMesa's 1 x slot default framebuffer (never read)
  GLuint program = 0, vao = 0, static_vbo = 0, dynamic_vbo = 0, character_ibo = 0;
  GLuint msaa_fbo = 0, msaa_colour = 0, msaa_depth = 0;     // drawn into when AA is on
  GLuint image_fbo = 0, image_colour = 0, image_depth = 0;  // resolve target / drawn into
  GLint u_view_proj = -1, u_light_dir = -1, u_eye = -1, u_ground = -1;
  const RenderScene* static_scene = nullptr;  // scene the static buffer was built for
  std::size_t static_hash = 0;
  GLsizei ground_vertices = 0, wall_vertices = 0;
  std::size_t index_agents = 0;
  SkinnedVertices skinned;
  std::vector<float> dynamic;
  bool full_redraw = false;              // every frame drawn whole (tests compare)
  std::vector<std::uint8_t> background;  // static scene alone, RGBA bottom-up
  std::size_t background_key_ = 0;       // scene + camera it was drawn for
  std::vector<std::uint8_t> patch;       // the agents' rectangle of the current frame
  std::array<int, 4> last_rect{0, 0, 0, 0};

  Impl(const RenderSettings& s, const Character& c) : settings(s), character(&c) {
    if (s.width <= 0 || s.height <= 0 || s.width > 16384 || s.height > 16384)
      throw InputError("", 0, "size", "width and height must be in 1..16384");
    if (s.msaa_samples < 1 || s.msaa_samples > 4)
      throw InputError("", 0, "msaa", "samples must be 1 (off), 2 or 4");
    keep_heap_for_llvmpipe();
    const int attribs[] = {OSMESA_FORMAT,
                           OSMESA_RGBA,
                           OSMESA_DEPTH_BITS,
                           24,
                           OSMESA_STENCIL_BITS,
                           0,
                           OSMESA_PROFILE,
                           OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION,
                           3,
                           OSMESA_CONTEXT_MINOR_VERSION,
                           3,
                           0};
    context = OSMesaCreateContextAttribs(attribs, nullptr);
    if (context == nullptr) throw RuntimeError("renderer: cannot create an OSMesa core context");
    slot = FramebufferSlots::acquire();
    os_buffer.assign(static_cast<std::size_t>(slot) * 4, 0);
    make_current();
    build_program();
    glGenVertexArrays(1, &vao);
    glGenBuffers(1, &static_vbo);
    glGenBuffers(1, &dynamic_vbo);
    glGenBuffers(1, &character_ibo);
    build_image_fbo(s.msaa_samples == 1);
    if (s.msaa_samples > 1) build_msaa();
  }

  ~Impl() {
    // A destructor must not throw: without a current context the GL objects cannot be deleted,
    // and destroying the context below frees them.
    if (context == nullptr) return;
    if (OSMesaMakeCurrent(context, os_buffer.data(), GL_UNSIGNED_BYTE, 1, slot))
      delete_gl_objects();
    OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
    OSMesaDestroyContext(context);
    FramebufferSlots::release(slot);
  }

  void delete_gl_objects() {
    glDeleteBuffers(1, &static_vbo);
    glDeleteBuffers(1, &dynamic_vbo);
    glDeleteBuffers(1, &character_ibo);
    glDeleteVertexArrays(1, &vao);
    if (msaa_fbo != 0) {
      glDeleteFramebuffers(1, &msaa_fbo);
      glDeleteRenderbuffers(1, &msaa_colour);
      glDeleteRenderbuffers(1, &msaa_depth);
    }
    glDeleteFramebuffers(1, &image_fbo);
    glDeleteRenderbuffers(1, &image_colour);
    if (image_depth != 0) glDeleteRenderbuffers(1, &image_depth);
    glDeleteProgram(program);
    glFinish();
  }

  void make_current() {
    if (!OSMesaMakeCurrent(context, os_buffer.data(), GL_UNSIGNED_BYTE, 1, slot))
      throw RuntimeError("renderer: OSMesaMakeCurrent failed");
  }

  // The single-sample image the frame is read from: the MSAA resolve target, or (AA off) the
  // framebuffer drawn into, then with a depth buffer.
  void build_image_fbo(bool with_depth) {
    glGenFramebuffers(1, &image_fbo);
    glGenRenderbuffers(1, &image_colour);
    glBindRenderbuffer(GL_RENDERBUFFER, image_colour);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, settings.width, settings.height);
    glBindFramebuffer(GL_FRAMEBUFFER, image_fbo);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, image_colour);
    if (with_depth) {
      glGenRenderbuffers(1, &image_depth);
      glBindRenderbuffer(GL_RENDERBUFFER, image_depth);
      glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, settings.width, settings.height);
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, image_depth);
    }
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw RuntimeError("renderer: image framebuffer incomplete");
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
  }

  void build_program() {
    const GLuint vs = compile(GL_VERTEX_SHADER, kVertexShader);
    const GLuint fs = compile(GL_FRAGMENT_SHADER, kFragmentShader);
    program = glCreateProgram();
    glAttachShader(program, vs);
    glAttachShader(program, fs);
    glLinkProgram(program);
    glDeleteShader(vs);
    glDeleteShader(fs);
    GLint ok = 0;
    glGetProgramiv(program, GL_LINK_STATUS, &ok);
    if (!ok) throw RuntimeError("renderer: shader link failed");
    u_view_proj = glGetUniformLocation(program, "u_view_proj");
    u_light_dir = glGetUniformLocation(program, "u_light_dir");
    u_eye = glGetUniformLocation(program, "u_eye");
    u_ground = glGetUniformLocation(program, "u_ground");
  }

  void build_msaa() {
    glGenFramebuffers(1, &msaa_fbo);
    glGenRenderbuffers(1, &msaa_colour);
    glGenRenderbuffers(1, &msaa_depth);
    glBindRenderbuffer(GL_RENDERBUFFER, msaa_colour);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, settings.msaa_samples, GL_RGBA8,
                                     settings.width, settings.height);
    glBindRenderbuffer(GL_RENDERBUFFER, msaa_depth);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, settings.msaa_samples, GL_DEPTH_COMPONENT24,
                                     settings.width, settings.height);
    glBindFramebuffer(GL_FRAMEBUFFER, msaa_fbo);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, msaa_colour);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, msaa_depth);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw RuntimeError("renderer: multisample framebuffer incomplete");
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
  }

  static std::size_t scene_hash(const RenderScene& scene) {
    std::size_t h = std::hash<float>{}(scene.wall_height_m);
    auto mix = [&h](float v) { h = h * 1000003U ^ std::hash<float>{}(v); };
    mix(scene.ground_min_m.x), mix(scene.ground_min_m.y), mix(scene.ground_max_m.x),
        mix(scene.ground_max_m.y);
    for (const auto& w : scene.walls) {
      mix(static_cast<float>(w.size()));
      for (const auto& p : w)
        mix(p.x), mix(p.y);
    }
    return h;
  }

  void upload_static(const RenderScene& scene) {
    const std::size_t h = scene_hash(scene);
    if (static_scene == &scene && static_hash == h && ground_vertices > 0) return;
    Mesh ground, walls;
    const auto& lo = scene.ground_min_m;
    const auto& hi = scene.ground_max_m;
    constexpr std::array<float, 3> kGround{0.56F, 0.56F, 0.53F};
    const Vec3f up(0, 1, 0);
    ground.triangle(to_gl(lo.x, lo.y, 0), to_gl(hi.x, lo.y, 0), to_gl(hi.x, hi.y, 0), up, kGround);
    ground.triangle(to_gl(lo.x, lo.y, 0), to_gl(hi.x, hi.y, 0), to_gl(lo.x, hi.y, 0), up, kGround);
    for (const auto& w : scene.walls)
      add_wall(walls, w, scene.wall_height_m);
    std::vector<float> all = ground.vertices;
    all.insert(all.end(), walls.vertices.begin(), walls.vertices.end());
    glBindBuffer(GL_ARRAY_BUFFER, static_vbo);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(all.size() * sizeof(float)), all.data(),
                 GL_STATIC_DRAW);
    ground_vertices = static_cast<GLsizei>(ground.vertex_count());
    wall_vertices = static_cast<GLsizei>(walls.vertex_count());
    static_scene = &scene;
    static_hash = h;
  }

  void upload_indices(std::size_t agents) {
    if (index_agents == agents) return;
    const auto& base = character->indices();
    const auto v = static_cast<unsigned>(character->vertex_count());
    std::vector<unsigned> all;
    all.reserve(base.size() * agents);
    for (std::size_t a = 0; a < agents; ++a)
      for (unsigned i : base)
        all.push_back(i + static_cast<unsigned>(a) * v);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, character_ibo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(all.size() * sizeof(unsigned)),
                 all.data(), GL_STATIC_DRAW);
    index_agents = agents;
  }

  // Skins every agent into the dynamic buffer (GL frame), then appends the highlight disk.
  std::size_t fill_dynamic(const RenderScene& scene, const AnimationPlan& plan, std::size_t frame,
                           std::size_t& disk_first) {
    const std::size_t nv = character->vertex_count();
    const auto& base_colours = character->base_colours();
    const auto& regions = character->regions();
    dynamic.resize(plan.agent_count * nv * kFloatsPerVertex);
    float* out = dynamic.data();
    for (std::size_t a = 0; a < plan.agent_count; ++a) {
      const AgentFrame& af = plan.at(frame, a);
      character->skin(af.pose, skinned);
      const AgentColours colours = agent_colours(scene.agents[a]);
      // model +Z must point along the heading (cos h, sin h) in the sim frame = (cos h, 0, -sin h)
      // in GL: a rotation about +Y by h + pi/2.
      const float yaw = af.heading_rad + static_cast<float>(M_PI / 2);
      const float c = std::cos(yaw), s = std::sin(yaw);
      const Vec3f at = to_gl(af.position_m.x, af.position_m.y, 0);
      for (std::size_t v = 0; v < nv; ++v) {
        const auto& p = skinned.positions_m[v];
        const auto& n = skinned.normals[v];
        *out++ = c * p[0] + s * p[2] + at.x();
        *out++ = p[1];
        *out++ = -s * p[0] + c * p[2] + at.z();
        *out++ = c * n[0] + s * n[2];
        *out++ = n[1];
        *out++ = -s * n[0] + c * n[2];
        const auto& col = region_colour(colours, regions[v], base_colours[v]);
        *out++ = col[0];
        *out++ = col[1];
        *out++ = col[2];
      }
    }
    disk_first = plan.agent_count * nv;
    Mesh disks;
    for (std::size_t a = 0; a < plan.agent_count; ++a)
      if (scene.agents[a].role == AgentRole::highlighted)
        add_disk(disks, plan.at(frame, a).position_m, kHighlightDiskRadiusM, 0.015F,
                 kHighlightDiskColour);
    dynamic.insert(dynamic.end(), disks.vertices.begin(), disks.vertices.end());
    return disks.vertex_count();
  }

  static void bind_layout() {
    const auto stride = static_cast<GLsizei>(kFloatsPerVertex * sizeof(float));
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, nullptr);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride,
                          reinterpret_cast<const void*>(3 * sizeof(float)));
    glVertexAttribPointer(2, 3, GL_FLOAT, GL_FALSE, stride,
                          reinterpret_cast<const void*>(6 * sizeof(float)));
    for (GLuint i = 0; i < 3; ++i)
      glEnableVertexAttribArray(i);
  }

  // Pixel rectangle (x0, y0, x1, y1; GL rows from the bottom) that holds every projected agent
  // and disk vertex, 2 px margin. A triangle whose vertices are all in front of the camera
  // projects inside their hull, so nothing an agent covers lies outside. Full frame when a
  // vertex is behind the near plane.
  std::array<int, 4> agents_rect(const Eigen::Matrix4f& vp) const {
    const int w = settings.width, h = settings.height;
    if (dynamic.empty()) return {0, 0, 0, 0};
    float x0 = 1e30F, y0 = 1e30F, x1 = -1e30F, y1 = -1e30F;
    for (std::size_t i = 0; i + 2 < dynamic.size(); i += kFloatsPerVertex) {
      const Eigen::Vector4f c = vp * Eigen::Vector4f(dynamic[i], dynamic[i + 1], dynamic[i + 2], 1);
      if (c.w() < 0.11F) return {0, 0, w, h};
      const float px = (c.x() / c.w() * 0.5F + 0.5F) * static_cast<float>(w);
      const float py = (c.y() / c.w() * 0.5F + 0.5F) * static_cast<float>(h);
      x0 = std::min(x0, px), x1 = std::max(x1, px), y0 = std::min(y0, py), y1 = std::max(y1, py);
    }
    constexpr float kMarginPx = 2.0F;
    const auto clampi = [](float v, int hi) {
      return static_cast<int>(std::clamp(v, 0.0F, static_cast<float>(hi)));
    };
    const std::array<int, 4> r{
        clampi(std::floor(x0 - kMarginPx), w), clampi(std::floor(y0 - kMarginPx), h),
        clampi(std::ceil(x1 + kMarginPx), w), clampi(std::ceil(y1 + kMarginPx), h)};
    if (r[2] <= r[0] || r[3] <= r[1]) return {0, 0, 0, 0};
    return r;
  }

  // Draws the static scene, and the agents when `agents`, inside `rect` only, resolves it and
  // reads it into `pixels` (rows of rect width, bottom-up).
  void draw_pass(const RenderScene& scene, const std::array<int, 4>& rect, bool agents,
                 std::size_t disk_first, std::size_t disk_vertices, std::size_t agent_count,
                 std::vector<std::uint8_t>& pixels) {
    const int rw = rect[2] - rect[0], rh = rect[3] - rect[1];
    glBindFramebuffer(GL_FRAMEBUFFER, msaa_fbo != 0 ? msaa_fbo : image_fbo);
    glViewport(0, 0, settings.width, settings.height);
    glEnable(GL_SCISSOR_TEST);
    glScissor(rect[0], rect[1], rw, rh);
    glClearColor(0.72F, 0.78F, 0.84F, 1.0F);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST);
    glEnable(GL_CULL_FACE);
    glCullFace(GL_BACK);
    glUseProgram(program);
    set_camera(scene.camera);
    glBindVertexArray(vao);

    glBindBuffer(GL_ARRAY_BUFFER, static_vbo);
    bind_layout();
    glUniform1i(u_ground, 1);
    glDrawArrays(GL_TRIANGLES, 0, ground_vertices);
    glUniform1i(u_ground, 0);
    if (wall_vertices > 0) glDrawArrays(GL_TRIANGLES, ground_vertices, wall_vertices);

    if (agents && !dynamic.empty() && agent_count > 0) {
      glBindBuffer(GL_ARRAY_BUFFER, dynamic_vbo);
      glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(dynamic.size() * sizeof(float)),
                   dynamic.data(), GL_STREAM_DRAW);
      bind_layout();
      glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, character_ibo);
      if (disk_vertices > 0)
        glDrawArrays(GL_TRIANGLES, static_cast<GLint>(disk_first),
                     static_cast<GLsizei>(disk_vertices));
      glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(character->indices().size() * agent_count),
                     GL_UNSIGNED_INT, nullptr);
    }
    glBindVertexArray(0);

    if (msaa_fbo != 0) {
      glBindFramebuffer(GL_READ_FRAMEBUFFER, msaa_fbo);
      glBindFramebuffer(GL_DRAW_FRAMEBUFFER, image_fbo);
      glBlitFramebuffer(rect[0], rect[1], rect[2], rect[3], rect[0], rect[1], rect[2], rect[3],
                        GL_COLOR_BUFFER_BIT, GL_NEAREST);
    }
    glDisable(GL_SCISSOR_TEST);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, image_fbo);
    glReadBuffer(GL_COLOR_ATTACHMENT0);
    pixels.resize(static_cast<std::size_t>(rw) * rh * 4);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(rect[0], rect[1], rw, rh, GL_RGBA, GL_UNSIGNED_BYTE, pixels.data());
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
  }

  // The camera is fixed and the ground and walls do not move, so the static scene is drawn once
  // (the background) and each frame redraws only the rectangle the agents cover: llvmpipe's
  // cost is mostly fill (MSAA clear, per-sample depth, ground shading, resolve), which then
  // scales with that rectangle instead of the frame. Pixels are the same as a full redraw
  // (rasterisation does not depend on the scissor; tested).
  void render(const RenderScene& scene, const AnimationPlan& plan, std::size_t frame, Image& out) {
    if (plan.agent_count != scene.agents.size())
      throw InputError("", 0, "agents", "animation plan and render scene differ in agent count");
    if (frame >= plan.frame_count() && plan.agent_count > 0)
      throw InputError("", 0, "frame", "beyond the end of the animation");
    make_current();
    upload_static(scene);
    upload_indices(plan.agent_count);
    std::size_t disk_first = 0;
    const std::size_t disk_vertices =
        plan.agent_count > 0 ? fill_dynamic(scene, plan, frame, disk_first) : 0;
    if (plan.agent_count == 0) dynamic.clear();
    const int w = settings.width, h = settings.height;
    const std::array<int, 4> full{0, 0, w, h};

    out.width = w;
    out.height = h;
    if (full_redraw) {
      draw_pass(scene, full, true, disk_first, disk_vertices, plan.agent_count, out.rgba);
    } else {
      const std::size_t key = background_key(scene);
      if (background.empty() || key != background_key_) {
        draw_pass(scene, full, false, 0, 0, 0, background);
        background_key_ = key;
      }
      out.rgba = background;
      const auto rect = agents_rect(view_proj(scene.camera));
      if (rect[2] > rect[0]) {
        draw_pass(scene, rect, true, disk_first, disk_vertices, plan.agent_count, patch);
        const std::size_t row_bytes = static_cast<std::size_t>(rect[2] - rect[0]) * 4;
        for (int r = rect[1]; r < rect[3]; ++r)
          std::memcpy(out.rgba.data() + (static_cast<std::size_t>(r) * w + rect[0]) * 4,
                      patch.data() + static_cast<std::size_t>(r - rect[1]) * row_bytes, row_bytes);
      }
      last_rect = rect;
    }
    if (const GLenum err = glGetError(); err != GL_NO_ERROR)
      throw RuntimeError("renderer: OpenGL error " + std::to_string(err));
  }

  std::size_t background_key(const RenderScene& scene) const {
    std::size_t k = scene_hash(scene);
    for (const float v : {scene.camera.eye_m[0], scene.camera.eye_m[1], scene.camera.eye_m[2],
                          scene.camera.target_m[0], scene.camera.target_m[1],
                          scene.camera.target_m[2], scene.camera.vertical_fov_deg})
      k = k * 1000003U ^ std::hash<float>{}(v);
    return k;
  }

  Eigen::Matrix4f view_proj(const Camera& cam) const {
    const Vec3f eye = to_gl(cam.eye_m[0], cam.eye_m[1], cam.eye_m[2]);
    const Vec3f target = to_gl(cam.target_m[0], cam.target_m[1], cam.target_m[2]);
    const float aspect = static_cast<float>(settings.width) / static_cast<float>(settings.height);
    return perspective(cam.vertical_fov_deg * static_cast<float>(M_PI) / 180.0F, aspect, 0.1F,
                       500.0F) *
           look_at(eye, target, Vec3f(0, 1, 0));
  }

  void set_camera(const Camera& cam) {
    const Vec3f eye = to_gl(cam.eye_m[0], cam.eye_m[1], cam.eye_m[2]);
    const Eigen::Matrix4f vp = view_proj(cam);
    glUniformMatrix4fv(u_view_proj, 1, GL_FALSE, vp.data());  // Eigen is column-major like GL
    const Vec3f light = Vec3f(0.35F, 0.85F, 0.40F).normalized();
    glUniform3f(u_light_dir, light.x(), light.y(), light.z());
    glUniform3f(u_eye, eye.x(), eye.y(), eye.z());
  }
};

Renderer::Renderer(const RenderSettings& settings, const Character& character)
    : impl_(std::make_unique<Impl>(settings, character)) {}
Renderer::Renderer(Renderer&&) noexcept = default;
Renderer& Renderer::operator=(Renderer&&) noexcept = default;
Renderer::~Renderer() = default;

void Renderer::render(const RenderScene& scene, const AnimationPlan& plan, std::size_t frame,
                      Image& out) {
  impl_->render(scene, plan, frame, out);
}

void Renderer::set_full_redraw(bool on) {
  impl_->full_redraw = on;
}

std::string Renderer::gl_description() const {
  impl_->make_current();
  return std::string(reinterpret_cast<const char*>(glGetString(GL_VERSION))) + " / " +
         reinterpret_cast<const char*>(glGetString(GL_RENDERER));
}

}  // namespace pdm::renderer
