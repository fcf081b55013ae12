#include "baton/sim/mujoco_render.hpp"

#include <dlfcn.h>
#include <mujoco/mujoco.h>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "baton/error.hpp"
#include "baton/sim/output_file.hpp"
#include "baton/sim/trial.hpp"
#include "common/shell_quote.hpp"

namespace baton::sim {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// ---------------------------------------------------------------------------------------------
// PNG (8-bit RGB, filter 0 on every row, zlib-compressed), CRCs from zlib.

void put32(std::string& out, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8)
    out.push_back(static_cast<char>((v >> s) & 0xff));
}

void chunk(std::string& out, const char* type, const std::string& data) {
  put32(out, static_cast<std::uint32_t>(data.size()));
  std::string body(type, 4);
  body += data;
  out += body;
  put32(out, static_cast<std::uint32_t>(crc32(0, reinterpret_cast<const Bytef*>(body.data()),
                                              static_cast<uInt>(body.size()))));
}

// ---------------------------------------------------------------------------------------------
// OSMesa, loaded at run time (GL/osmesa.h's values).

constexpr unsigned kOsmesaRgba = 0x1908;    // OSMESA_RGBA = GL_RGBA
constexpr unsigned kUnsignedByte = 0x1401;  // GL_UNSIGNED_BYTE
using CreateContextExt = void* (*)(unsigned, int, int, int, void*);
using MakeCurrent = unsigned char (*)(void*, void*, unsigned, int, int);
using DestroyContext = void (*)(void*);

// The Fig. 7 camera: beside the robot and the person (the robot on the left, the person on the
// right), slightly above the handover height.
void fig7_camera(mjvCamera& cam) {
  mjv_defaultCamera(&cam);
  cam.type = mjCAMERA_FREE;
  cam.lookat[0] = 0.55;
  cam.lookat[1] = 0.0;
  cam.lookat[2] = 0.45;
  cam.distance = 2.1;
  cam.azimuth = 90.0;  // looking along +y_w: +x_w (towards the person) to the right
  cam.elevation = -12.0;
}

}  // namespace

void write_png(const std::filesystem::path& file, const Image& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != static_cast<std::size_t>(image.width) * image.height * 3) {
    throw Error(file.string() + ": no image to write");
  }
  std::string raw;
  const std::size_t row = static_cast<std::size_t>(image.width) * 3;
  raw.reserve((row + 1) * image.height);
  for (int y = 0; y < image.height; ++y) {
    raw.push_back(0);
    raw.append(reinterpret_cast<const char*>(image.rgb.data()) + y * row, row);
  }
  uLongf size = compressBound(static_cast<uLong>(raw.size()));
  std::string packed(size, '\0');
  if (compress2(reinterpret_cast<Bytef*>(packed.data()), &size,
                reinterpret_cast<const Bytef*>(raw.data()), static_cast<uLong>(raw.size()),
                6) != Z_OK) {
    throw Error(file.string() + ": cannot compress the image");
  }
  packed.resize(size);
  std::string png("\x89PNG\r\n\x1a\n", 8);
  std::string header;
  put32(header, static_cast<std::uint32_t>(image.width));
  put32(header, static_cast<std::uint32_t>(image.height));
  header += std::string("\x08\x02\x00\x00\x00", 5);  // 8 bits, RGB, deflate, filter 0, no interlace
  chunk(png, "IHDR", header);
  chunk(png, "IDAT", packed);
  chunk(png, "IEND", "");
  write_output_file(file, png);
}

// ---------------------------------------------------------------------------------------------
// WorldRenderer

struct WorldRenderer::Impl {
  void* library = nullptr;
  void* context = nullptr;
  DestroyContext destroy = nullptr;
  std::vector<std::uint8_t> window;  // OSMesa's (unused) window buffer
  const mjModel* model = nullptr;    // the model the scene and the GL context were made for
  mjvScene scene{};
  mjrContext gl{};
  mjvOption option{};
  mjvCamera camera{};
  std::vector<std::uint8_t> pixels;  // bottom-up, as GL reads them
  bool made = false;

  void make_for(const mjModel* m) {
    if (made) {
      mjr_freeContext(&gl);
      mjv_freeScene(&scene);
      made = false;
    }
    mjv_defaultScene(&scene);
    mjv_makeScene(m, &scene, 2000);
    mjr_defaultContext(&gl);
    mjr_makeContext(m, &gl, mjFONTSCALE_150);
    if (!gl.offFBO) {
      mjv_freeScene(&scene);
      throw Error("rendering: MuJoCo could not make its offscreen buffer in the OSMesa context");
    }
    mjr_setBuffer(mjFB_OFFSCREEN, &gl);
    made = true;
    model = m;
  }

  ~Impl() {
    if (made) {
      mjr_freeContext(&gl);
      mjv_freeScene(&scene);
    }
    if (context && destroy) destroy(context);
    // The library stays loaded: MuJoCo keeps the GL function pointers it resolved from it.
  }
};

WorldRenderer::WorldRenderer() : impl_(std::make_unique<Impl>()) {
  Impl& r = *impl_;
  std::string why;
  for (const char* name : {"libOSMesa.so.8", "libOSMesa.so.6", "libOSMesa.so"}) {
    r.library = dlopen(name, RTLD_NOW | RTLD_GLOBAL);
    if (r.library) break;
    if (why.empty()) why = dlerror();
  }
  if (!r.library) {
    throw Error("rendering needs OSMesa (offscreen OpenGL) and it cannot be loaded (" + why +
                "): install libosmesa6 (scripts/install-deps)");
  }
  const auto create =
      reinterpret_cast<CreateContextExt>(dlsym(r.library, "OSMesaCreateContextExt"));
  const auto make_current = reinterpret_cast<MakeCurrent>(dlsym(r.library, "OSMesaMakeCurrent"));
  r.destroy = reinterpret_cast<DestroyContext>(dlsym(r.library, "OSMesaDestroyContext"));
  if (!create || !make_current || !r.destroy) {
    throw Error("rendering: the OSMesa library lacks OSMesaCreateContextExt/OSMesaMakeCurrent");
  }
  r.context = create(kOsmesaRgba, 24, 8, 0, nullptr);
  if (!r.context) throw Error("rendering: OSMesa could not create a GL context");
  r.window.assign(static_cast<std::size_t>(kMaxWidth) * kMaxHeight * 4, 0);
  if (!make_current(r.context, r.window.data(), kUnsignedByte, kMaxWidth, kMaxHeight)) {
    throw Error("rendering: OSMesa could not make its GL context current");
  }
  mjv_defaultOption(&r.option);
  for (int g = 0; g < mjNGROUP; ++g)
    r.option.sitegroup[g] = 0;  // the F/T sensor's site is not drawn
  fig7_camera(r.camera);
}

WorldRenderer::~WorldRenderer() = default;

std::string wrap_caption(std::string_view text, int width,
                         const std::function<int(char)>& glyph_width) {
  std::string out;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    std::string_view line = text.substr(start, end - start);
    while (true) {
      // The longest prefix that fits, then back to its last space if the line goes on.
      int used = 0;
      std::size_t fit = 0;
      while (fit < line.size() && used + glyph_width(line[fit]) <= width)
        used += glyph_width(line[fit++]);
      if (fit == line.size()) break;
      const std::size_t space = line.substr(0, fit + 1).rfind(' ');
      const std::size_t cut =
          space != std::string_view::npos && space > 0 ? space : std::max<std::size_t>(fit, 1);
      out.append(line.substr(0, cut)).push_back('\n');
      line.remove_prefix(std::min(line.size(), cut + (line[cut] == ' ' ? 1 : 0)));
    }
    out.append(line);
    if (end == text.size()) break;
    out.push_back('\n');
    start = end + 1;
  }
  return out;
}

void WorldRenderer::render(const MujocoWorld& world, int width, int height,
                           std::string_view caption, std::string_view detail, Image& image) {
  Impl& r = *impl_;
  if (width < 16 || height < 16 || width > kMaxWidth || height > kMaxHeight) {
    throw Error("rendering: image size " + std::to_string(width) + "x" + std::to_string(height) +
                " is outside [16, " + std::to_string(kMaxWidth) + "]x[16, " +
                std::to_string(kMaxHeight) + "]");
  }
  const mjModel* m = world.mj_model();
  if (m != r.model) r.make_for(m);
  // mjv_updateScene takes a non-const mjData for its own scratch use; it reads the state only.
  mjv_updateScene(m, const_cast<mjData*>(world.mj_data()), &r.option, nullptr, &r.camera, mjCAT_ALL,
                  &r.scene);
  const mjrRect viewport{0, 0, width, height};
  mjr_render(viewport, &r.scene, &r.gl);
  // mjr_overlay draws the text a glyph's width in from the left edge; keep as much on the right.
  const auto glyph = [&](char c) {
    const auto k = static_cast<unsigned char>(c);
    return k < 127 ? r.gl.charWidthBig[k] : r.gl.charWidthBig[static_cast<int>('?')];
  };
  const std::string text = wrap_caption(caption, width - 4 * glyph('M'), glyph);
  const std::string text2(detail);
  mjr_overlay(mjFONT_BIG, mjGRID_TOPLEFT, viewport, text.c_str(), text2.c_str(), &r.gl);
  r.pixels.resize(static_cast<std::size_t>(width) * height * 3);
  mjr_readPixels(r.pixels.data(), nullptr, viewport, &r.gl);
  image.width = width;
  image.height = height;
  image.rgb.resize(r.pixels.size());
  const std::size_t row = static_cast<std::size_t>(width) * 3;
  for (int y = 0; y < height; ++y) {
    std::memcpy(image.rgb.data() + y * row, r.pixels.data() + (height - 1 - y) * row, row);
  }
}

// ---------------------------------------------------------------------------------------------
// TrialFilm

struct TrialFilm::Impl {
  Impl(std::filesystem::path d, const FilmOptions& o) : dir(std::move(d)), options(o) {}
  std::filesystem::path dir;
  FilmOptions options;
  WorldRenderer renderer;
  FILE* ffmpeg = nullptr;
  double next_frame = 0.0;
  bool started = false;
  handover::State phase = handover::State::idle;
  std::vector<Image> strip;
  Image frame, tile;
  FilmReport report;

  const MujocoWorld& world_of(const Trial& trial) const {
    const auto* w = dynamic_cast<const MujocoWorld*>(&trial.world());
    if (!w) {
      throw Error("rendering needs the physics world (--world mujoco); this trial runs in the " +
                  std::string(trial.world().name()) + " world");
    }
    return *w;
  }

  void add_strip_frame(const Trial& trial, const std::string& label) {
    const auto t0 = Clock::now();
    const std::string number = std::to_string(strip.size() + 1);
    char when[48];
    std::snprintf(when, sizeof when, "t = %.2f s", trial.time());
    renderer.render(world_of(trial), options.tile_width, options.tile_height,
                    number + "  " + label + "\n" + when, "", tile);
    strip.push_back(tile);
    report.render_s += seconds_since(t0);
  }

  ~Impl() {
    if (ffmpeg) pclose(ffmpeg);
  }
};

TrialFilm::TrialFilm(std::filesystem::path dir, FilmOptions options)
    : impl_(std::make_unique<Impl>(std::move(dir), options)) {
  Impl& f = *impl_;
  check_output_folder(f.dir);
  if (!(options.fps > 0.0 && options.fps <= 240.0) || options.columns < 1) {
    throw Error("rendering: fps must be in (0, 240] and the film strip needs a column");
  }
  if (!options.video) return;
  if (std::system("ffmpeg -hide_banner -loglevel error -version > /dev/null 2>&1") != 0) {
    throw Error(
        "rendering: ffmpeg is not installed or does not run (trial.mp4 needs it: install ffmpeg "
        "with scripts/install-deps)");
  }
  // A dead ffmpeg must give an error on write, not kill the program.
  std::signal(SIGPIPE, SIG_IGN);
  const std::filesystem::path video = f.dir / "trial.mp4";
  const std::string command =
      "ffmpeg -hide_banner -loglevel error -y -f rawvideo -pix_fmt rgb24 -s " +
      std::to_string(options.width) + "x" + std::to_string(options.height) + " -r " +
      std::to_string(options.fps) +
      " -i - -c:v libx264 -preset veryfast -crf 23 -pix_fmt yuv420p -movflags +faststart " +
      common::shell_quote(video.string());
  f.ffmpeg = popen(command.c_str(), "w");
  if (!f.ffmpeg) throw Error(video.string() + ": cannot start ffmpeg");
  f.report.video = video;
}

TrialFilm::~TrialFilm() = default;

void TrialFilm::capture(const Trial& trial) {
  Impl& f = *impl_;
  const handover::State phase = trial.skill().state();
  if (f.options.film_strip && (!f.started || phase != f.phase)) {
    f.add_strip_frame(trial, f.started ? std::string(handover::to_string(phase)) : "start");
  }
  f.started = true;
  f.phase = phase;
  if (!f.ffmpeg || trial.time() + 1e-9 < f.next_frame) return;
  const auto t0 = Clock::now();
  char when[48];
  std::snprintf(when, sizeof when, "t = %.2f s", trial.time());
  f.renderer.render(f.world_of(trial), f.options.width, f.options.height,
                    std::string(handover::to_string(phase)) + "\n" + when, "", f.frame);
  f.report.render_s += seconds_since(t0);
  const auto t1 = Clock::now();
  while (trial.time() + 1e-9 >= f.next_frame) {
    if (std::fwrite(f.frame.rgb.data(), 1, f.frame.rgb.size(), f.ffmpeg) != f.frame.rgb.size()) {
      pclose(f.ffmpeg);
      f.ffmpeg = nullptr;
      throw Error(f.report.video.string() +
                  ": ffmpeg stopped taking frames (is the folder "
                  "writable, and does ffmpeg have libx264?)");
    }
    ++f.report.frames;
    f.next_frame += 1.0 / f.options.fps;
  }
  f.report.encode_s += seconds_since(t1);
}

FilmReport TrialFilm::finish(const Trial& trial) {
  Impl& f = *impl_;
  if (f.options.film_strip) {
    const TrialSummary& s = trial.summary();
    f.add_strip_frame(
        trial, s.success ? std::string("end: success") : std::string("end: ") + reason(s.outcome));
  }
  const auto t0 = Clock::now();
  if (f.ffmpeg) {
    const int status = pclose(f.ffmpeg);
    f.ffmpeg = nullptr;
    if (status != 0) {
      throw Error(f.report.video.string() +
                  ": ffmpeg failed to write the video (is the folder writable?)");
    }
  }
  if (f.options.film_strip && !f.strip.empty()) {
    const int gap = 6, cols = std::min<int>(f.options.columns, static_cast<int>(f.strip.size()));
    const int rows = (static_cast<int>(f.strip.size()) + cols - 1) / cols;
    const int tw = f.options.tile_width, th = f.options.tile_height;
    Image sheet;
    sheet.width = cols * tw + (cols + 1) * gap;
    sheet.height = rows * th + (rows + 1) * gap;
    sheet.rgb.assign(static_cast<std::size_t>(sheet.width) * sheet.height * 3, 255);
    for (std::size_t i = 0; i < f.strip.size(); ++i) {
      const int x0 = gap + static_cast<int>(i % cols) * (tw + gap);
      const int y0 = gap + static_cast<int>(i / cols) * (th + gap);
      for (int y = 0; y < th; ++y) {
        std::memcpy(sheet.rgb.data() + (static_cast<std::size_t>(y0 + y) * sheet.width + x0) * 3,
                    f.strip[i].rgb.data() + static_cast<std::size_t>(y) * tw * 3,
                    static_cast<std::size_t>(tw) * 3);
      }
    }
    f.report.film_strip = f.dir / "film_strip.png";
    write_png(f.report.film_strip, sheet);
    f.report.strip_frames = f.strip.size();
  }
  f.report.encode_s += seconds_since(t0);
  return f.report;
}

}  // namespace baton::sim
