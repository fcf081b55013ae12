#pragma once
// Pictures of the physics world (docs/physics.md, "Rendering"): offscreen OpenGL through OSMesa
// (no display; loaded at run time, so a machine without it gets a clear error, not a crash),
// MuJoCo's renderer, a camera beside the robot and the person like the paper's Fig. 7. A
// TrialFilm records a trial as `film_strip.png` (one numbered frame per phase transition) and
// `trial.mp4` (ffmpeg, H.264, 30 fps, real time, the phase name and the time as a caption).
//
// Setup and rendering allocate and throw baton::Error naming the cause (no OSMesa, no ffmpeg, an
// output that cannot be written). Rendering is not part of the control loop: a trial that is
// filmed steps exactly as one that is not.

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "baton/handover/skill.hpp"
#include "baton/sim/mujoco_world.hpp"

namespace baton::sim {

class Trial;

/// An RGB image, rows top to bottom, 3 bytes a pixel.
struct Image {
  int width = 0;                  ///< [px]
  int height = 0;                 ///< [px]
  std::vector<std::uint8_t> rgb;  ///< width × height × 3 bytes, rows top to bottom
};

/// Writes `image` as a PNG file. Throws baton::Error naming the file.
void write_png(const std::filesystem::path& file, const Image& image);

/// `text` with each line broken at its spaces (a word wider than a line at any character) so
/// that no line is wider than `width` [px], `glyph_width(c)` being character c's width [px]: a
/// caption that fits its frame. Lines end at '\n'; a broken line loses the space it broke at.
std::string wrap_caption(std::string_view text, int width,
                         const std::function<int(char)>& glyph_width);

/// An offscreen renderer of MuJoCo worlds (one OSMesa context; one thread).
class WorldRenderer {
 public:
  /// Largest image [px] (the model's offscreen buffer, mujoco_model_xml).
  static constexpr int kMaxWidth = 1280;
  static constexpr int kMaxHeight = 960;  ///< [px], see kMaxWidth
  /// Creates the GL context. Throws baton::Error if OSMesa cannot be loaded or fails.
  WorldRenderer();
  ~WorldRenderer();
  WorldRenderer(const WorldRenderer&) = delete;
  WorldRenderer& operator=(const WorldRenderer&) = delete;

  /// Renders `world` as it is now, from the Fig. 7 camera, `width` × `height` px (at most
  /// kMaxWidth × kMaxHeight), with `caption` (wrapped to the image's width: wrap_caption) and
  /// `detail` in the top-left corner.
  void render(const MujocoWorld& world, int width, int height, std::string_view caption,
              std::string_view detail, Image& image);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// What a film of a trial writes.
struct FilmOptions {
  bool video = true;       ///< trial.mp4
  bool film_strip = true;  ///< film_strip.png
  int width = 640;         ///< video frame width [px]
  int height = 480;        ///< video frame height [px]
  int tile_width = 480;    ///< film strip frame width [px]
  int tile_height = 360;   ///< film strip frame height [px]
  int columns = 4;         ///< film strip frames per row
  double fps = 30.0;       ///< video frames per second of trial time [1/s]
};

/// What a film cost and wrote.
struct FilmReport {
  std::filesystem::path film_strip;  ///< film_strip.png; empty if not written
  std::filesystem::path video;       ///< trial.mp4; empty if not written
  std::size_t frames = 0;            ///< video frames written
  std::size_t strip_frames = 0;      ///< film strip frames drawn
  double render_s = 0.0;             ///< wall time rendering (GL) [s]
  double encode_s = 0.0;             ///< wall time writing the PNG and feeding ffmpeg [s]
};

/// Films a trial in the physics world: capture() after every Trial::step (and once before the
/// first), finish() at the end.
class TrialFilm {
 public:
  /// Checks that `dir` is writable and (for the video) that ffmpeg runs; throws baton::Error
  /// naming the cause.
  explicit TrialFilm(std::filesystem::path dir, FilmOptions options = {});
  ~TrialFilm();
  TrialFilm(const TrialFilm&) = delete;
  TrialFilm& operator=(const TrialFilm&) = delete;

  /// Renders a video frame when the next one is due (every 1/fps of trial time) and a film strip
  /// frame when the skill's phase changed. Throws baton::Error if the world is not a MujocoWorld.
  void capture(const Trial& trial);
  /// Writes film_strip.png, closes trial.mp4. Throws baton::Error naming the file.
  FilmReport finish(const Trial& trial);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace baton::sim
