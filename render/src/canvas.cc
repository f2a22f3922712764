#include "shapetrack/render/canvas.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/osmesa.h>
#include <GL/gl.h>
#include <GL/glext.h>

#include <stb_rect_pack.h>
#include <stb_truetype.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

#include "shapetrack/io/files.h"
#include "shapetrack/tracker/core/validation.h"

namespace shapetrack::render {

const char* const kDefaultFontPath = SHAPETRACK_FONT_REGULAR;
const char* const kDefaultBoldFontPath = SHAPETRACK_FONT_BOLD;

std::string CanvasOptions::Validate() const {
  tracker::OptionErrors e;
  e.Check(width >= 1 && width <= 8192, "width", "must be in [1, 8192]");
  e.Check(height >= 1 && height <= 8192, "height", "must be in [1, 8192]");
  e.Check(samples >= 1 && samples <= 16, "samples", "must be in [1, 16]");
  e.Check(!font_path.empty(), "font_path", "must not be empty");
  return e.Join();
}

namespace {

using tracker::kPi;

struct Vertex {
  float x, y;
  float r, g, b, a;
  float u, v, textured;
};

const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec2 a_pos;
layout(location = 1) in vec4 a_color;
layout(location = 2) in vec3 a_uvt;
uniform vec2 u_size;
out vec4 v_color;
out vec3 v_uvt;
void main() {
  gl_Position = vec4(a_pos.x / u_size.x * 2.0 - 1.0, 1.0 - a_pos.y / u_size.y * 2.0, 0.0, 1.0);
  v_color = a_color;
  v_uvt = a_uvt;
}
)";

// Shapes (everything but glyphs) use this one: without the atlas lookup, which llvmpipe's
// fragment code evaluated for every pixel of every fill (masked branches run both sides), a
// frame costs about a third less CPU (docs/performance.md, issue 28 item 9). Same result:
// the textured shader's coverage is 1.0 for untextured vertices.
const char* kPlainFragmentShader = R"(#version 330 core
in vec4 v_color;
in vec3 v_uvt;
out vec4 o_color;
void main() {
  o_color = vec4(v_color.rgb, v_color.a * 1.0);
}
)";

const char* kFragmentShader = R"(#version 330 core
in vec4 v_color;
in vec3 v_uvt;
uniform sampler2D u_atlas;
out vec4 o_color;
void main() {
  float coverage = v_uvt.z > 0.5 ? texture(u_atlas, v_uvt.xy).r : 1.0;
  o_color = vec4(v_color.rgb, v_color.a * coverage);
}
)";

// Baked pixel sizes of the glyph atlas; other sizes scale the nearest larger one.
constexpr std::array<float, 6> kBakedSizes = {10.0f, 13.0f, 16.0f, 20.0f, 26.0f, 36.0f};
constexpr int kAtlasWidth = 2048;
constexpr int kAtlasHeight = 1024;

std::vector<int> Codepoints() {
  std::vector<int> cps;
  for (int c = 32; c <= 126; ++c) cps.push_back(c);
  for (int c = 160; c <= 255; ++c) cps.push_back(c);
  for (int c = 0x391; c <= 0x3C9; ++c) cps.push_back(c);
  for (int c : {0x2013, 0x2014, 0x2022, 0x2026, 0x2190, 0x2192, 0x2212, 0x2248, 0x2264, 0x2265, 0x221A, 0x0394})
    cps.push_back(c);
  return cps;
}

// Decodes one UTF-8 code point; invalid bytes yield U+FFFD and advance one byte.
int NextCodepoint(std::string_view s, std::size_t& i) {
  const auto c = static_cast<unsigned char>(s[i]);
  auto cont = [&](std::size_t k) -> int {
    if (i + k >= s.size()) return -1;
    const auto b = static_cast<unsigned char>(s[i + k]);
    return (b & 0xC0) == 0x80 ? (b & 0x3F) : -1;
  };
  if (c < 0x80) { ++i; return c; }
  if ((c & 0xE0) == 0xC0) {
    const int b1 = cont(1);
    if (b1 >= 0) { i += 2; return ((c & 0x1F) << 6) | b1; }
  } else if ((c & 0xF0) == 0xE0) {
    const int b1 = cont(1), b2 = cont(2);
    if (b1 >= 0 && b2 >= 0) { i += 3; return ((c & 0x0F) << 12) | (b1 << 6) | b2; }
  } else if ((c & 0xF8) == 0xF0) {
    const int b1 = cont(1), b2 = cont(2), b3 = cont(3);
    if (b1 >= 0 && b2 >= 0 && b3 >= 0) { i += 4; return ((c & 0x07) << 18) | (b1 << 12) | (b2 << 6) | b3; }
  }
  ++i;
  return 0xFFFD;
}

struct Face {
  std::string data;
  stbtt_fontinfo info{};
  float ascent = 0, descent = 0;  // font units
  // chars[size index][glyph index]
  std::vector<std::vector<stbtt_packedchar>> chars;
};

}  // namespace

struct Canvas::Impl {
  CanvasOptions options;
  OSMesaContext context = nullptr;
  std::vector<unsigned char> dummy_buffer;
  int width = 0, height = 0, samples = 1;
  GLuint msaa_fbo = 0, msaa_color = 0, msaa_depth = 0;
  GLuint resolve_fbo = 0, resolve_color = 0;
  GLuint program = 0, vao = 0, vbo = 0, atlas = 0;
  GLuint plain_program = 0;   ///< for untextured batches (kPlainFragmentShader)
  GLint u_size = -1, u_size_plain = -1;
  std::vector<Vertex> batch;
  bool batch_textured = false;  ///< the batch holds glyphs (drawn with `program`) or shapes only
  std::vector<std::uint8_t> readback;
  std::array<Face, 2> faces;
  std::unordered_map<int, int> glyph_index;

  void MakeCurrent() {
    if (!OSMesaMakeCurrent(context, dummy_buffer.data(), GL_UNSIGNED_BYTE, 4, 4))
      throw std::runtime_error("OSMesaMakeCurrent failed");
  }

  void CreateFramebuffers() {
    GLint max_samples = 1;
    glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
    samples = std::max(1, std::min(options.samples, static_cast<int>(max_samples)));
    glGenFramebuffers(1, &msaa_fbo);
    glGenRenderbuffers(1, &msaa_color);
    glGenRenderbuffers(1, &msaa_depth);
    glBindRenderbuffer(GL_RENDERBUFFER, msaa_color);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples > 1 ? samples : 0, GL_RGBA8, width, height);
    glBindRenderbuffer(GL_RENDERBUFFER, msaa_depth);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples > 1 ? samples : 0, GL_DEPTH24_STENCIL8, width, height);
    glBindFramebuffer(GL_FRAMEBUFFER, msaa_fbo);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, msaa_color);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER, msaa_depth);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw std::runtime_error("multisampled framebuffer incomplete");
    glGenFramebuffers(1, &resolve_fbo);
    glGenRenderbuffers(1, &resolve_color);
    glBindRenderbuffer(GL_RENDERBUFFER, resolve_color);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
    glBindFramebuffer(GL_FRAMEBUFFER, resolve_fbo);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, resolve_color);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw std::runtime_error("resolve framebuffer incomplete");
    glBindFramebuffer(GL_FRAMEBUFFER, msaa_fbo);
    glViewport(0, 0, width, height);
  }

  void DestroyFramebuffers() {
    glDeleteFramebuffers(1, &msaa_fbo);
    glDeleteFramebuffers(1, &resolve_fbo);
    glDeleteRenderbuffers(1, &msaa_color);
    glDeleteRenderbuffers(1, &msaa_depth);
    glDeleteRenderbuffers(1, &resolve_color);
  }

  static GLuint Compile(GLenum type, const char* source) {
    const GLuint shader = glCreateShader(type);
    glShaderSource(shader, 1, &source, nullptr);
    glCompileShader(shader);
    GLint ok = 0;
    glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (!ok) {
      char log[2048];
      glGetShaderInfoLog(shader, sizeof(log), nullptr, log);
      throw std::runtime_error(std::string("shader compile failed: ") + log);
    }
    return shader;
  }

  void CreatePipeline() {
    const GLuint vs = Compile(GL_VERTEX_SHADER, kVertexShader);
    const GLuint fs = Compile(GL_FRAGMENT_SHADER, kFragmentShader);
    program = glCreateProgram();
    glAttachShader(program, vs);
    glAttachShader(program, fs);
    glLinkProgram(program);
    GLint ok = 0;
    glGetProgramiv(program, GL_LINK_STATUS, &ok);
    if (!ok) throw std::runtime_error("shader link failed");
    const GLuint plain_fs = Compile(GL_FRAGMENT_SHADER, kPlainFragmentShader);
    plain_program = glCreateProgram();
    glAttachShader(plain_program, vs);
    glAttachShader(plain_program, plain_fs);
    glLinkProgram(plain_program);
    glGetProgramiv(plain_program, GL_LINK_STATUS, &ok);
    if (!ok) throw std::runtime_error("shader link failed");
    glDeleteShader(vs);
    glDeleteShader(fs);
    glDeleteShader(plain_fs);
    u_size_plain = glGetUniformLocation(plain_program, "u_size");
    glUseProgram(program);
    u_size = glGetUniformLocation(program, "u_size");
    glUniform1i(glGetUniformLocation(program, "u_atlas"), 0);
    glGenVertexArrays(1, &vao);
    glBindVertexArray(vao);
    glGenBuffers(1, &vbo);
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, sizeof(Vertex), reinterpret_cast<void*>(offsetof(Vertex, x)));
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, sizeof(Vertex), reinterpret_cast<void*>(offsetof(Vertex, r)));
    glEnableVertexAttribArray(2);
    glVertexAttribPointer(2, 3, GL_FLOAT, GL_FALSE, sizeof(Vertex), reinterpret_cast<void*>(offsetof(Vertex, u)));
    glEnable(GL_BLEND);
    glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_CULL_FACE);
  }

  void CreateAtlas() {
    const std::vector<int> cps = Codepoints();
    for (std::size_t i = 0; i < cps.size(); ++i) glyph_index[cps[i]] = static_cast<int>(i);
    std::vector<unsigned char> pixels(static_cast<std::size_t>(kAtlasWidth) * kAtlasHeight, 0);
    stbtt_pack_context pack;
    if (!stbtt_PackBegin(&pack, pixels.data(), kAtlasWidth, kAtlasHeight, 0, 1, nullptr))
      throw std::runtime_error("stbtt_PackBegin failed");
    const std::array<std::string, 2> paths = {options.font_path,
                                              options.bold_font_path.empty() ? options.font_path : options.bold_font_path};
    for (int f = 0; f < 2; ++f) {
      Face& face = faces[f];
      face.data = io::ReadFile(paths[f]);
      const auto* bytes = reinterpret_cast<const unsigned char*>(face.data.data());
      if (!stbtt_InitFont(&face.info, bytes, stbtt_GetFontOffsetForIndex(bytes, 0)))
        throw std::runtime_error(paths[f] + ": not a TrueType font");
      int ascent = 0, descent = 0, gap = 0;
      stbtt_GetFontVMetrics(&face.info, &ascent, &descent, &gap);
      face.ascent = static_cast<float>(ascent);
      face.descent = static_cast<float>(descent);
      face.chars.assign(kBakedSizes.size(), std::vector<stbtt_packedchar>(cps.size()));
      std::vector<int> cps_copy = cps;
      for (std::size_t s = 0; s < kBakedSizes.size(); ++s) {
        stbtt_pack_range range{};
        range.font_size = kBakedSizes[s];
        range.first_unicode_codepoint_in_range = 0;
        range.array_of_unicode_codepoints = cps_copy.data();
        range.num_chars = static_cast<int>(cps_copy.size());
        range.chardata_for_range = face.chars[s].data();
        if (!stbtt_PackFontRanges(&pack, bytes, 0, &range, 1))
          throw std::runtime_error("glyph atlas too small");
      }
    }
    stbtt_PackEnd(&pack);
    glGenTextures(1, &atlas);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, atlas);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_R8, kAtlasWidth, kAtlasHeight, 0, GL_RED, GL_UNSIGNED_BYTE, pixels.data());
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  }

  void Push(const Vec2& p, const Color& c, float u = 0, float v = 0, float t = 0) {
    // A batch is all glyphs or all shapes (one program each), flushed where the kind changes so
    // the drawing order, and so the blending, stays that of the calls.
    const bool textured = t > 0.5f;
    if (textured != batch_textured) {
      Flush();
      batch_textured = textured;
    }
    batch.push_back(Vertex{static_cast<float>(p.x()), static_cast<float>(p.y()), c.r, c.g, c.b, c.a, u, v, t});
  }
  void Tri(const Vec2& a, const Vec2& b, const Vec2& c, const Color& color) {
    Push(a, color);
    Push(b, color);
    Push(c, color);
  }
  void Quad(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d, const Color& color) {
    Tri(a, b, c, color);
    Tri(a, c, d, color);
  }

  void QuadC(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d, const Color& ca, const Color& cb,
             const Color& cc, const Color& cd) {
    Push(a, ca); Push(b, cb); Push(c, cc);
    Push(a, ca); Push(c, cc); Push(d, cd);
  }

  // Fringe anti-aliasing (used when the framebuffer is not multisampled): every edge gets a
  // 1 px wide strip whose alpha falls from the fill's alpha to 0, centered on the true edge.
  bool fringe() const { return samples <= 1; }

  void FillConvex(const std::vector<Vec2>& p, const Color& color) {
    const std::size_t n = p.size();
    if (!fringe()) {
      for (std::size_t i = 1; i + 1 < n; ++i) Tri(p[0], p[i], p[i + 1], color);
      return;
    }
    double area = 0;
    for (std::size_t i = 0; i < n; ++i) area += p[i].x() * p[(i + 1) % n].y() - p[(i + 1) % n].x() * p[i].y();
    const double orient = area >= 0 ? 1.0 : -1.0;  // +1: counter-clockwise in (x right, y down) math sense
    std::vector<Vec2> inner(n), outer(n);
    for (std::size_t i = 0; i < n; ++i) {
      const Vec2& prev = p[(i + n - 1) % n];
      const Vec2& next = p[(i + 1) % n];
      Vec2 d0 = p[i] - prev, d1 = next - p[i];
      if (d0.norm() < 1e-12 || d1.norm() < 1e-12) { inner[i] = outer[i] = p[i]; continue; }
      d0.normalize(); d1.normalize();
      // Outward normals for the polygon's orientation.
      const Vec2 n0 = orient * Vec2(d0.y(), -d0.x()), n1 = orient * Vec2(d1.y(), -d1.x());
      Vec2 mid = n0 + n1;
      if (mid.norm() < 1e-9) mid = n0;
      mid.normalize();
      const double cosine = std::max(mid.dot(n1), 0.25);
      const Vec2 off = mid * (0.5 / cosine);
      inner[i] = p[i] - off;
      outer[i] = p[i] + off;
    }
    const Color clear = color.WithAlpha(0.0f);
    for (std::size_t i = 1; i + 1 < n; ++i) Tri(inner[0], inner[i], inner[i + 1], color);
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t j = (i + 1) % n;
      QuadC(inner[i], inner[j], outer[j], outer[i], color, color, clear, clear);
    }
  }

  // One stroke strip between per-vertex centers with offset vectors `dir` (length = 1 px offset).
  void StrokeStrip(const std::vector<Vec2>& pts, const std::vector<Vec2>& dir, double width, const Color& color) {
    const double h = width / 2.0;
    if (!fringe()) {
      for (std::size_t i = 0; i + 1 < pts.size(); ++i)
        Quad(pts[i] + dir[i] * h, pts[i + 1] + dir[i + 1] * h, pts[i + 1] - dir[i + 1] * h, pts[i] - dir[i] * h, color);
      return;
    }
    // Lines thinner than 1 px: a 1 px strip with coverage folded into alpha.
    const double core = std::max(h - 0.5, 0.0);
    const Color body = width < 1.0 ? color.WithAlpha(color.a * static_cast<float>(width)) : color;
    const Color clear = color.WithAlpha(0.0f);
    const double outer = core + 1.0;
    for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
      const Vec2 li = pts[i] + dir[i] * core, lj = pts[i + 1] + dir[i + 1] * core;
      const Vec2 ri = pts[i] - dir[i] * core, rj = pts[i + 1] - dir[i + 1] * core;
      if (core > 0) Quad(li, lj, rj, ri, body);
      QuadC(li, lj, pts[i + 1] + dir[i + 1] * outer, pts[i] + dir[i] * outer, body, body, clear, clear);
      QuadC(ri, rj, pts[i + 1] - dir[i + 1] * outer, pts[i] - dir[i] * outer, body, body, clear, clear);
    }
  }

  void Flush() {
    if (batch.empty()) return;
    const bool glyphs = batch_textured || options.glyph_shader_for_shapes;
    glUseProgram(glyphs ? program : plain_program);
    glUniform2f(glyphs ? u_size : u_size_plain, static_cast<float>(width), static_cast<float>(height));
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(batch.size() * sizeof(Vertex)), batch.data(), GL_STREAM_DRAW);
    glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(batch.size()));
    batch.clear();
  }

  // Size index to sample glyphs from and the scale from it to `size`.
  std::pair<int, double> BakedFor(double size) const {
    for (std::size_t s = 0; s < kBakedSizes.size(); ++s)
      if (kBakedSizes[s] >= size - 0.25) return {static_cast<int>(s), size / kBakedSizes[s]};
    return {static_cast<int>(kBakedSizes.size()) - 1, size / kBakedSizes.back()};
  }

  int Glyph(int cp) const {
    auto it = glyph_index.find(cp);
    if (it == glyph_index.end()) it = glyph_index.find('?');
    return it->second;
  }
};

Canvas::Canvas(const CanvasOptions& options) : impl_(std::make_unique<Impl>()) {
  tracker::ThrowIfInvalid("canvas options", options.Validate());
  impl_->options = options;
  impl_->width = options.width;
  impl_->height = options.height;
  impl_->dummy_buffer.assign(4 * 4 * 4, 0);
  const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 0, OSMESA_STENCIL_BITS, 0,
                         OSMESA_PROFILE, OSMESA_CORE_PROFILE, OSMESA_CONTEXT_MAJOR_VERSION, 3,
                         OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
  impl_->context = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!impl_->context) throw std::runtime_error("OSMesaCreateContextAttribs failed (need GL 3.3 core)");
  try {
    impl_->MakeCurrent();
    impl_->CreatePipeline();
    impl_->CreateAtlas();
    impl_->CreateFramebuffers();
  } catch (...) {
    OSMesaDestroyContext(impl_->context);
    throw;
  }
}

Canvas::~Canvas() {
  if (impl_ && impl_->context) OSMesaDestroyContext(impl_->context);
}

int Canvas::width() const { return impl_->width; }
int Canvas::height() const { return impl_->height; }
int Canvas::samples() const { return impl_->samples; }

void Canvas::Resize(int width, int height) {
  if (width < 1 || height < 1 || width > 8192 || height > 8192)
    throw std::invalid_argument("Canvas::Resize: size must be in [1, 8192]");
  impl_->MakeCurrent();
  impl_->batch.clear();
  impl_->DestroyFramebuffers();
  impl_->width = width;
  impl_->height = height;
  impl_->CreateFramebuffers();
}

void Canvas::Clear(const Color& color) {
  impl_->MakeCurrent();
  impl_->batch.clear();
  glBindFramebuffer(GL_FRAMEBUFFER, impl_->msaa_fbo);
  glViewport(0, 0, impl_->width, impl_->height);
  glClearColor(color.r, color.g, color.b, color.a);
  glClearStencil(0);
  glClear(GL_COLOR_BUFFER_BIT | GL_STENCIL_BUFFER_BIT);
}

namespace {
bool IsConvex(const std::vector<Vec2>& p) {
  const std::size_t n = p.size();
  int sign = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 a = p[(i + 1) % n] - p[i];
    const Vec2 b = p[(i + 2) % n] - p[(i + 1) % n];
    const double cross = a.x() * b.y() - a.y() * b.x();
    if (std::abs(cross) < 1e-12) continue;
    const int s = cross > 0 ? 1 : -1;
    if (sign == 0) sign = s;
    else if (s != sign) return false;
  }
  return true;
}
}  // namespace

void Canvas::FillPolygon(const std::vector<Vec2>& points, const Color& color) {
  if (points.size() < 3) return;
  Impl& m = *impl_;
  if (IsConvex(points)) {
    m.FillConvex(points, color);
    return;
  }
  // Non-convex: the stencil trick. Every fan triangle inverts the stencil; pixels covered an odd
  // number of times are inside (even-odd rule). Multisampled stencil keeps the edges smooth.
  m.Flush();
  glEnable(GL_STENCIL_TEST);
  glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
  glStencilFunc(GL_ALWAYS, 0, 0xFF);
  glStencilOp(GL_KEEP, GL_KEEP, GL_INVERT);
  for (std::size_t i = 1; i + 1 < points.size(); ++i) m.Tri(points[0], points[i], points[i + 1], color);
  m.Flush();
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  glStencilFunc(GL_NOTEQUAL, 0, 0xFF);
  glStencilOp(GL_ZERO, GL_ZERO, GL_ZERO);
  double x0 = points[0].x(), x1 = x0, y0 = points[0].y(), y1 = y0;
  for (const Vec2& p : points) {
    x0 = std::min(x0, p.x()); x1 = std::max(x1, p.x());
    y0 = std::min(y0, p.y()); y1 = std::max(y1, p.y());
  }
  m.Quad({x0 - 1, y0 - 1}, {x1 + 1, y0 - 1}, {x1 + 1, y1 + 1}, {x0 - 1, y1 + 1}, color);
  m.Flush();
  glDisable(GL_STENCIL_TEST);
  if (m.fringe()) {
    // Edge fringe outside the stencil-filled interior.
    const std::size_t n = points.size();
    double area = 0;
    for (std::size_t i = 0; i < n; ++i)
      area += points[i].x() * points[(i + 1) % n].y() - points[(i + 1) % n].x() * points[i].y();
    const double orient = area >= 0 ? 1.0 : -1.0;
    const Color clear = color.WithAlpha(0.0f);
    for (std::size_t i = 0; i < n; ++i) {
      const Vec2& a = points[i];
      const Vec2& b = points[(i + 1) % n];
      Vec2 d = b - a;
      if (d.norm() < 1e-12) continue;
      d.normalize();
      const Vec2 out = orient * Vec2(d.y(), -d.x()) * 0.75;
      m.QuadC(a, b, b + out, a + out, color, color, clear, clear);
    }
  }
}

void Canvas::FillRect(double x0, double y0, double x1, double y1, const Color& color) {
  impl_->Quad({x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}, color);
}

void Canvas::FillTriangles(const std::vector<Vec2>& vertices, const std::vector<Color>& colors) {
  for (std::size_t t = 0; t * 3 + 2 < vertices.size() && t < colors.size(); ++t)
    impl_->Tri(vertices[3 * t], vertices[3 * t + 1], vertices[3 * t + 2], colors[t]);
}

void Canvas::FillQuads(const std::vector<Vec2>& corners, const std::vector<Color>& colors) {
  for (std::size_t q = 0; q * 4 + 3 < corners.size() && q < colors.size(); ++q)
    impl_->Quad(corners[4 * q], corners[4 * q + 1], corners[4 * q + 2], corners[4 * q + 3], colors[q]);
}

void Canvas::FillCircle(const Vec2& center, double radius, const Color& color) {
  if (radius <= 0) return;
  const int n = std::clamp(static_cast<int>(radius * 2.0), 12, 96);
  std::vector<Vec2> pts;
  pts.reserve(n);
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * kPi * i / n;
    pts.push_back(center + Vec2(radius * std::cos(a), radius * std::sin(a)));
  }
  impl_->FillConvex(pts, color);
}

void Canvas::StrokePolyline(const std::vector<Vec2>& input, double width, const Color& color, bool closed,
                            double dash) {
  // Drop repeated points: they have no direction.
  std::vector<Vec2> pts;
  for (const Vec2& p : input)
    if (pts.empty() || (p - pts.back()).norm() > 1e-9) pts.push_back(p);
  if (closed && pts.size() > 2 && (pts.front() - pts.back()).norm() < 1e-9) pts.pop_back();
  if (pts.size() < 2 || width <= 0) return;
  if (closed) pts.push_back(pts.front());
  const double h = width / 2.0;
  if (dash > 0) {
    // Dashes: walk the arc length, emitting separate segments (no joins).
    bool on = true;
    double left = dash;
    for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
      Vec2 a = pts[i];
      const Vec2 b = pts[i + 1];
      double seg = (b - a).norm();
      const Vec2 dir = (b - a) / seg;
      while (seg > 1e-9) {
        const double step = std::min(seg, left);
        const Vec2 e = a + dir * step;
        if (on) {
          const Vec2 n(-dir.y(), dir.x());
          impl_->StrokeStrip({a, e}, {n, n}, width, color);
        }
        a = e;
        seg -= step;
        left -= step;
        if (left <= 1e-9) {
          on = !on;
          left = dash;
        }
      }
    }
    return;
  }
  const std::size_t n = pts.size();
  // Miter direction at each vertex, scaled so that 1 unit is 1 px of perpendicular offset
  // (limited to 3 px per px; beyond that the join is clipped).
  std::vector<Vec2> dirs(n);
  auto normal = [&](std::size_t i) {
    const Vec2 d = (pts[i + 1] - pts[i]).normalized();
    return Vec2(-d.y(), d.x());
  };
  for (std::size_t i = 0; i < n; ++i) {
    if (i == 0 && !closed) {
      dirs[i] = normal(0);
    } else if (i == n - 1 && !closed) {
      dirs[i] = normal(n - 2);
    } else {
      const Vec2 n0 = normal(i == 0 ? n - 2 : i - 1);
      const Vec2 n1 = normal(i == n - 1 ? 0 : i);
      Vec2 mid = n0 + n1;
      if (mid.norm() < 1e-9) mid = n0;
      mid.normalize();
      dirs[i] = mid / std::max(mid.dot(n1), 1.0 / 3.0);
    }
  }
  (void)h;
  impl_->StrokeStrip(pts, dirs, width, color);
}

void Canvas::StrokeLine(const Vec2& a, const Vec2& b, double width, const Color& color) {
  StrokePolyline({a, b}, width, color);
}

void Canvas::StrokeCircle(const Vec2& center, double radius, double width, const Color& color) {
  const int n = std::clamp(static_cast<int>(radius * 2.0), 16, 128);
  std::vector<Vec2> pts;
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * kPi * i / n;
    pts.push_back(center + Vec2(radius * std::cos(a), radius * std::sin(a)));
  }
  StrokePolyline(pts, width, color, true);
}

void Canvas::Arrow(const Vec2& from, const Vec2& to, double width, double head, const Color& color) {
  const Vec2 d = to - from;
  const double len = d.norm();
  if (len < 1e-9) return;
  const Vec2 u = d / len;
  const double hl = std::min(head, len);
  const Vec2 base = to - u * hl;
  const Vec2 n(-u.y(), u.x());
  if (len > hl) StrokeLine(from, base + u * 0.5, width, color);
  impl_->FillConvex({to, base + n * (hl * 0.45), base - n * (hl * 0.45)}, color);
}

double Canvas::TextWidth(std::string_view text, double size, bool bold) const {
  const auto [s, scale] = impl_->BakedFor(size);
  const Face& face = impl_->faces[bold ? 1 : 0];
  double w = 0;
  for (std::size_t i = 0; i < text.size();) {
    const int g = impl_->Glyph(NextCodepoint(text, i));
    w += face.chars[s][g].xadvance;
  }
  return w * scale;
}

void Canvas::Text(double x, double y, std::string_view text, const TextStyle& style) {
  Impl& m = *impl_;
  const auto [s, scale] = m.BakedFor(style.size);
  const Face& face = m.faces[style.bold ? 1 : 0];
  const double font_scale = stbtt_ScaleForPixelHeight(&face.info, static_cast<float>(style.size));
  const double ascent = face.ascent * font_scale, descent = face.descent * font_scale;  // descent < 0
  double dx = 0, dy = 0;  // offset of the baseline start from (x, y), in text axes
  const double w = TextWidth(text, style.size, style.bold);
  if (style.halign == HAlign::kCenter) dx = -w / 2;
  if (style.halign == HAlign::kRight) dx = -w;
  switch (style.valign) {
    case VAlign::kTop: dy = ascent; break;
    case VAlign::kMiddle: dy = (ascent + descent) / 2; break;
    case VAlign::kBaseline: dy = 0; break;
    case VAlign::kBottom: dy = descent; break;
  }
  // Screen rotation: text axes (right, down) rotated counter-clockwise by angle on screen.
  const double ca = std::cos(style.angle), sa = std::sin(style.angle);
  auto to_screen = [&](double tx, double ty) { return Vec2(x + ca * tx + sa * ty, y - sa * tx + ca * ty); };
  float pen_x = 0, pen_y = 0;
  const Color& c = style.color;
  for (std::size_t i = 0; i < text.size();) {
    const int g = m.Glyph(NextCodepoint(text, i));
    stbtt_aligned_quad q;
    stbtt_GetPackedQuad(face.chars[s].data(), kAtlasWidth, kAtlasHeight, g, &pen_x, &pen_y, &q, 0);
    if (q.x1 <= q.x0) continue;
    const double x0 = dx + q.x0 * scale, x1 = dx + q.x1 * scale;
    const double y0 = dy + q.y0 * scale, y1 = dy + q.y1 * scale;
    const Vec2 a = to_screen(x0, y0), b = to_screen(x1, y0), cc = to_screen(x1, y1), d = to_screen(x0, y1);
    m.Push(a, c, q.s0, q.t0, 1);
    m.Push(b, c, q.s1, q.t0, 1);
    m.Push(cc, c, q.s1, q.t1, 1);
    m.Push(a, c, q.s0, q.t0, 1);
    m.Push(cc, c, q.s1, q.t1, 1);
    m.Push(d, c, q.s0, q.t1, 1);
  }
}

Image Canvas::Read() {
  Image image;
  ReadInto(image);
  return image;
}

void Canvas::ReadInto(Image& image) {
  Impl& m = *impl_;
  m.MakeCurrent();
  m.Flush();
  if (m.samples > 1) {  // resolve; a single-sampled framebuffer is read as it is (no 3.7 MB copy)
    glBindFramebuffer(GL_READ_FRAMEBUFFER, m.msaa_fbo);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, m.resolve_fbo);
    glBlitFramebuffer(0, 0, m.width, m.height, 0, 0, m.width, m.height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, m.resolve_fbo);
  } else {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, m.msaa_fbo);
  }
  image.width = m.width;
  image.height = m.height;
  image.rgb.resize(static_cast<std::size_t>(m.width) * m.height * 3);
  // RGBA is the driver's native read-back format (RGB would take a slow conversion path); the
  // alpha drop and the bottom-up to top-down flip happen in one pass here.
  m.readback.resize(static_cast<std::size_t>(m.width) * m.height * 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  glReadPixels(0, 0, m.width, m.height, GL_RGBA, GL_UNSIGNED_BYTE, m.readback.data());
  glBindFramebuffer(GL_FRAMEBUFFER, m.msaa_fbo);
  const GLenum err = glGetError();
  if (err != GL_NO_ERROR) throw std::runtime_error("OpenGL error " + std::to_string(err) + " while rendering");
  for (int y = 0; y < m.height; ++y) {
    const std::uint8_t* src = &m.readback[static_cast<std::size_t>(m.height - 1 - y) * m.width * 4];
    std::uint8_t* dst = &image.rgb[static_cast<std::size_t>(y) * m.width * 3];
    for (int x = 0; x < m.width; ++x) {
      dst[3 * x] = src[4 * x];
      dst[3 * x + 1] = src[4 * x + 1];
      dst[3 * x + 2] = src[4 * x + 2];
    }
  }
}

}  // namespace shapetrack::render
